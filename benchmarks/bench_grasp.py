"""Benchmark: the swivel search of the grasp solver against SLSQP on all 7 angles.

Run::

    python benchmarks/bench_grasp.py [--scenes 200] [--baseline-scenes N] [--json OUT]

Generated scenes: a right arm of an anthropometric body (1.75 m, 70 kg, male, JARM 1995
limits, weights displacement 1, potential 0.1, discomfort 1); each scene is a random
grasp point in front of the shoulder with a random grasp frame (outward normal facing
the body's side of the object, random wrap axis) and the default 25 candidate
rotations (-90..90 deg in 15 deg steps about the frame's Y and Z axes, identity once).
The wrist sits 8 cm behind and 3 cm above the contact, palm facing the object (a
stand-in for the hand model's palm placement). Scenes without any feasible candidate
are drawn again.

For every scene romkit solves all candidates in one `search_swivel` call (robust and
golden), timed as the minimum over `--repeats` runs. The baseline optimises the seven
angles of each candidate with ``scipy.optimize.minimize(method="SLSQP")`` from a
comfortable posture (`X0_DEG`; it solves more candidates than the middle of the limits
or the neutral posture, which sits on a limit): the same cost, the wrist position and
hand rotation as equality constraints (position difference and rotation vector of the
rotation difference), the limits as bounds, finite-difference gradients. A baseline
candidate counts as solved when SLSQP reports success with every constraint within
1e-6. Per scene the best solved candidate is compared with romkit's best. The target's
speed-up is per scene on the same candidates (SLSQP spends much of its time failing on
the infeasible ones); also printed: per feasible candidate, and the SLSQP time on a
scene's feasible candidates only against romkit's time on all of them. Success rates are
against a dense sweep of phi every 0.05 deg (`dense_sweep`), per candidate.

Whole commands: ``romkit grasp SCENE -o TMP`` on every example scene of
``mocap_samples/scenes``, as a user runs it (a new process each time, so the cold start
and the imports are included), against the baseline
``python -c "import numpy, scipy.spatial.transform"`` measured in the same run,
interleaved (baseline, then each command, per round). CPU time (user + system) of the
child from ``resource.getrusage(RUSAGE_CHILDREN)``, minimum over `--command-repeats`
rounds. ``romkit info`` of a take is timed beside them. Commands run with bytecode
caching on (`benchmarks/_env.py`), as an installed romkit does. Target: ``romkit grasp mug.yaml``
at most 1.5x the baseline. ``--commands-only`` runs only this part.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _env import command_env
from scipy.optimize import minimize

from romkit.arm import ArmModel, NaturalnessCost, WristPose, feasible_swivel
from romkit.arm.joint_limits import jarm_1995_limits
from romkit.arm.score import DEFAULT_WEIGHTS
from romkit.grasp.frames import candidate_rotations, candidate_wrist_poses, grasp_frame
from romkit.io.atomic import atomic_write
from romkit.posture.swivel import dense_sweep, search_swivel

WEIGHTS = {k: v for k, v in DEFAULT_WEIGHTS.items() if k != "density"}
#: Hand segment axes in grasp-frame coordinates for a right hand: palm (+X) facing the
#: object (-Z), fingers (-Y) along +Y, thumb (+Z) along -X.
R_WG_RIGHT = np.array([[0.0, 0.0, -1.0], [0.0, -1.0, 0.0], [-1.0, 0.0, 0.0]])
P_WG = np.array([0.0, -0.08, 0.03])
#: SLSQP start: shoulder flexion 30, abduction 20, elbow flexion 60 deg.
X0_DEG = np.array([30.0, 20.0, 0.0, 60.0, 0.0, 0.0, 0.0])


def make_arm() -> ArmModel:
    return ArmModel.from_anthropometry(1.75, 70.0, "male", side="right", shoulder=[-0.18, 1.45, 0])


def make_scenes(arm: ArmModel, limits, n: int, seed: int = 0) -> list[WristPose]:
    """`n` scenes of 25 candidate wrist poses, each with a feasible candidate."""
    rng = np.random.default_rng(seed)
    rots = candidate_rotations()
    scenes: list[WristPose] = []
    while len(scenes) < n:
        d = rng.normal(size=3)
        d[2] = abs(d[2]) + 0.3  # in front of the shoulder
        d /= np.linalg.norm(d)
        point = arm.shoulder + rng.uniform(0.3, 1.0) * (arm.reach + 0.06) * d
        normal = rng.normal(size=3)
        normal /= np.linalg.norm(normal)
        if normal @ (arm.shoulder - point) < 0:
            normal = -normal
        frame = grasp_frame(point, normal, rng.normal(size=3))
        poses = candidate_wrist_poses(frame, point, rots, (R_WG_RIGHT, P_WG))
        if feasible_swivel(arm, poses, limits).starts.size:
            scenes.append(poses)
    return scenes


def _rotvec(M: np.ndarray) -> np.ndarray:
    w = 0.5 * np.array([M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1]])
    s = np.linalg.norm(w)
    theta = np.arctan2(s, 0.5 * (np.trace(M) - 1.0))
    return w * (theta / s) if s > 1e-12 else w


def slsqp_candidate(arm, cost, limits, R, p) -> tuple[bool, float, float]:
    """SLSQP on the 7 angles for one wrist pose: (solved, cost, seconds)."""

    def constraint(v):
        fk = arm.forward(v)
        return np.r_[fk.wrist - p, _rotvec(R.T @ fk.hand_rotation)]

    x0 = np.clip(np.radians(X0_DEG), limits.lower, limits.upper)
    t0 = time.perf_counter()
    res = minimize(
        lambda v: float(cost.total(v)),
        x0,
        method="SLSQP",
        bounds=list(zip(limits.lower, limits.upper, strict=True)),
        constraints=[{"type": "eq", "fun": constraint}],
        options={"maxiter": 200, "ftol": 1e-10},
    )
    dt = time.perf_counter() - t0
    ok = bool(res.success) and np.abs(constraint(res.x)).max() <= 1e-6
    return ok, float(cost.total(res.x)) if ok else np.inf, dt


def time_romkit(arm, cost, limits, scenes, method, repeats) -> tuple[np.ndarray, list]:
    times, results = [], []
    for poses in scenes:
        best = np.inf
        for _ in range(repeats):
            t0 = time.perf_counter()
            r = search_swivel(arm, cost, poses, limits, method=method)
            best = min(best, time.perf_counter() - t0)
        times.append(best)
        results.append(r)
    return np.array(times), results


def run(args: argparse.Namespace) -> dict:
    arm, limits = make_arm(), jarm_1995_limits()
    cost = NaturalnessCost(arm, limits, WEIGHTS)
    scenes = make_scenes(arm, limits, args.scenes, args.seed)
    n_cand = scenes[0].shape[0]
    search_swivel(arm, cost, scenes[0], limits)  # warm-up
    t_rob, res_rob = time_romkit(arm, cost, limits, scenes, "robust", args.repeats)
    t_gol, res_gol = time_romkit(arm, cost, limits, scenes, "golden", args.repeats)
    all_poses = WristPose(
        np.concatenate([s.rotation for s in scenes]), np.concatenate([s.position for s in scenes])
    )
    _, ref = dense_sweep(arm, cost, all_poses, limits)
    c_rob = np.concatenate([r.cost for r in res_rob])
    c_gol = np.concatenate([r.cost for r in res_gol])
    ok = np.isfinite(ref)
    rate = {m: float(np.mean(c[ok] <= ref[ok] * (1 + 1e-6))) for m, c in
            (("robust", c_rob), ("golden", c_gol))}  # fmt: skip
    n_base = min(args.baseline_scenes or args.scenes, args.scenes)
    cand_base, cand_time = [], []
    for poses in scenes[:n_base]:
        out = [slsqp_candidate(arm, cost, limits, poses.rotation[i], poses.position[i])
               for i in range(n_cand)]  # fmt: skip
        cand_base.append([c for _, c, _ in out])
        cand_time.append([t for _, _, t in out])
    cand_base, cand_time = np.array(cand_base), np.array(cand_time)
    best_base, t_base = cand_base.min(axis=1), cand_time.sum(axis=1)
    best_rob = np.array([r.cost[r.best] for r in res_rob[:n_base]])
    both = np.isfinite(best_base)
    cand_rob = c_rob[: n_base * n_cand].reshape(n_base, n_cand)
    cand_both = np.isfinite(cand_base) & np.isfinite(cand_rob)
    t_base_feas = np.where(np.isfinite(cand_rob), cand_time, 0.0).sum(axis=1)
    return {
        "scenes": args.scenes,
        "candidates_per_scene": int(n_cand),
        "feasible_candidates": int(np.isfinite(c_rob).sum()),
        "dense_feasible_candidates": int(ok.sum()),
        "robust_ms_per_scene": _stats(t_rob * 1e3),
        "golden_ms_per_scene": _stats(t_gol * 1e3),
        "success_rate_vs_dense": rate,
        "baseline_scenes": int(n_base),
        "slsqp_ms_per_scene": _stats(t_base * 1e3),
        "slsqp_ms_per_scene_feasible_only": _stats(t_base_feas * 1e3),
        "slsqp_solved_candidates": float(np.mean(np.isfinite(cand_base))),
        "slsqp_solved_of_feasible": float(np.mean(np.isfinite(cand_base[np.isfinite(cand_rob)]))),
        "slsqp_scenes_with_a_solution": int(both.sum()),
        "speedup_median": float(np.median(t_base) / np.median(t_rob[:n_base])),
        "speedup_total": float(t_base.sum() / t_rob[:n_base].sum()),
        "speedup_median_feasible_only": float(np.median(t_base_feas) / np.median(t_rob[:n_base])),
        "slsqp_ms_per_feasible_candidate": _stats(cand_time[np.isfinite(cand_rob)] * 1e3),
        "romkit_ms_per_candidate": float(np.median(t_rob) * 1e3 / n_cand),
        "best_cost_ratio_romkit_over_slsqp": _stats(best_rob[both] / best_base[both]),
        "share_scenes_romkit_le_slsqp": float(np.mean(best_rob[both] <= best_base[both] + 1e-9)),
        "share_candidates_romkit_le_slsqp": float(
            np.mean(cand_rob[cand_both] <= cand_base[cand_both] + 1e-9)
        ),
    }


def _stats(x: np.ndarray) -> dict:
    x = np.asarray(x, dtype=float)
    if not x.size:
        return {"min": float("nan"), "median": float("nan"), "max": float("nan")}
    return {"min": float(x.min()), "median": float(np.median(x)), "max": float(x.max())}


def print_table(r: dict) -> None:
    def row(name: str, s: dict, unit: str = "") -> None:
        print(f"{name:44s} {s['min']:10.4g} {s['median']:10.4g} {s['max']:10.4g} {unit}")

    print(f"{r['scenes']} scenes x {r['candidates_per_scene']} candidates, "
          f"{r['feasible_candidates']} feasible candidates")  # fmt: skip
    print(f"{'':44s} {'min':>10s} {'median':>10s} {'max':>10s}")
    row("romkit robust, ms per scene", r["robust_ms_per_scene"], "ms")
    row("romkit golden, ms per scene", r["golden_ms_per_scene"], "ms")
    row(f"SLSQP, ms per scene ({r['baseline_scenes']} scenes)", r["slsqp_ms_per_scene"], "ms")
    row("SLSQP, feasible candidates only", r["slsqp_ms_per_scene_feasible_only"], "ms")
    row("best cost romkit robust / SLSQP", r["best_cost_ratio_romkit_over_slsqp"])
    row("SLSQP, ms per feasible candidate", r["slsqp_ms_per_feasible_candidate"], "ms")
    per = r["slsqp_ms_per_feasible_candidate"]["median"] / r["romkit_ms_per_candidate"]
    print(f"speed-up robust vs SLSQP, same candidates: {r['speedup_median']:.1f}x (median "
          f"scene), {r['speedup_total']:.1f}x (totals); per feasible candidate {per:.1f}x; "
          f"SLSQP on the feasible candidates only vs romkit on all: "
          f"{r['speedup_median_feasible_only']:.1f}x")  # fmt: skip
    print(f"SLSQP solved {r['slsqp_solved_candidates']:.1%} of all candidates, "
          f"{r['slsqp_solved_of_feasible']:.1%} of the feasible ones; "
          f"scenes with a solution: {r['slsqp_scenes_with_a_solution']}")  # fmt: skip
    print(f"romkit <= SLSQP + 1e-9: {r['share_scenes_romkit_le_slsqp']:.1%} of scenes (best), "
          f"{r['share_candidates_romkit_le_slsqp']:.1%} of candidates both solved")  # fmt: skip
    rate = r["success_rate_vs_dense"]
    print(f"success vs dense sweep (0.05 deg, 1e-6 relative) on "
          f"{r['dense_feasible_candidates']} candidates: robust {rate['robust']:.2%}, "
          f"golden {rate['golden']:.2%}")  # fmt: skip
    fast = r["speedup_median"] >= 50 and r["share_scenes_romkit_le_slsqp"] == 1.0
    print(f"target >= 50x faster at equal or lower cost: {'met' if fast else 'NOT met'}")
    print(f"target robust success >= 99.5%: {'met' if rate['robust'] >= 0.995 else 'NOT met'}")


def example_scenes(repeats: int = 3) -> list[dict]:
    """Solve every example scene of mocap_samples/scenes end to end (hand model included).

    Times ``solve_scene`` (the real palm placement and finger closing, the shipped ROM
    model's density term), minimum over `repeats`, after a warm-up.
    """
    from romkit.rom import RomModel
    from romkit.scene import load_scene, solve_scene

    rom = RomModel.default()
    rows = []
    folder = Path(__file__).resolve().parents[1] / "mocap_samples" / "scenes"
    for path in sorted(folder.glob("*.yaml")):
        scene = load_scene(path)
        solve_scene(scene, rom=rom)
        times = []
        for _ in range(repeats):
            t = time.perf_counter()
            sol = solve_scene(scene, rom=rom)
            times.append(time.perf_counter() - t)
        r = sol.best
        rows.append({
            "scene": path.name, "arms": len(sol.results), "candidates": r.n_candidates,
            "feasible": int(r.feasible.sum()), "success": sol.success,
            "cost": r.cost if sol.success else None, "seconds": min(times),
        })  # fmt: skip
    return rows


def print_examples(rows: list[dict]) -> None:
    print("example scenes (romkit grasp end to end, hand closing included):")
    print(f"  {'scene':<22} {'arms':>4} {'cand':>5} {'feasible':>8} {'cost':>8} {'ms':>8}")
    for r in rows:
        cost = f"{r['cost']:.4g}" if r["success"] else "none"
        print(f"  {r['scene']:<22} {r['arms']:4d} {r['candidates']:5d} {r['feasible']:8d} "
              f"{cost:>8} {1000 * r['seconds']:8.1f}")  # fmt: skip


#: Whole ``romkit grasp mug.yaml`` at most this many times the import baseline (CPU).
TARGET_COMMAND_RATIO = 1.5
BASELINE = "import numpy, scipy.spatial.transform"
SCENES = Path(__file__).resolve().parents[1] / "mocap_samples" / "scenes"


def _child_cpu(cmd: list[str]) -> float:
    """CPU seconds (user + system) of one child process running `cmd`."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False,
                   env=command_env())  # fmt: skip
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def whole_commands(repeats: int = 5) -> dict:
    """CPU time of whole commands (cold start included) and of the import baseline."""
    script = Path(sys.executable).parent / "romkit"  # the entry point a user runs
    romkit = [str(script)] if script.is_file() else [sys.executable, "-m", "romkit.cli"]
    take = SCENES.parent / "reach.bvh"
    with tempfile.TemporaryDirectory() as out:
        commands = {"baseline": [sys.executable, "-c", BASELINE]}
        for path in sorted(SCENES.glob("*.yaml")):
            commands[f"grasp {path.name}"] = romkit + ["grasp", str(path), "-o", out]
        commands[f"info {take.name}"] = romkit + ["info", str(take)]
        for cmd in commands.values():  # warm the file cache once
            _child_cpu(cmd)
        cpu: dict[str, list[float]] = {name: [] for name in commands}
        for _ in range(repeats):
            for name, cmd in commands.items():
                cpu[name].append(_child_cpu(cmd))
    base = min(cpu["baseline"])
    rows = [
        {"command": name, "cpu_s": min(t), "cpu_median_s": float(np.median(t)),
         "ratio": min(t) / base}
        for name, t in cpu.items()
    ]  # fmt: skip
    mug = next(r["ratio"] for r in rows if r["command"] == "grasp mug.yaml")
    return {"repeats": repeats, "rows": rows, "mug_ratio": mug, "target": TARGET_COMMAND_RATIO}


def print_commands(r: dict) -> None:
    print(f"whole commands, CPU s (user+sys) of a new process, min (median) of {r['repeats']}; "
          f"baseline: python -c \"{BASELINE}\"")  # fmt: skip
    for row in r["rows"]:
        print(f"  {row['command']:<28} {row['cpu_s']:7.3f} ({row['cpu_median_s']:.3f})"
              f" {row['ratio']:6.2f}x")  # fmt: skip
    ok = r["mug_ratio"] <= r["target"]
    print(f"target romkit grasp mug.yaml <= {r['target']:g}x the baseline: "
          f"{r['mug_ratio']:.2f}x {'met' if ok else 'NOT met'}")  # fmt: skip


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenes", type=int, default=200)
    ap.add_argument("--baseline-scenes", type=int, default=None,
                    help="scenes also solved with SLSQP (default: all; ~2-3 s each)")  # fmt: skip
    ap.add_argument("--repeats", type=int, default=3, help="romkit timing repeats per scene")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", type=Path, metavar="OUT", help="also write the results here")
    ap.add_argument("--command-repeats", type=int, default=5, help="rounds of whole commands")
    ap.add_argument("--commands-only", action="store_true", help="only the whole commands")
    args = ap.parse_args(argv)
    commands = whole_commands(args.command_repeats)
    print_commands(commands)
    if args.commands_only:
        result = {"whole_commands": commands}
    else:
        examples = example_scenes(args.repeats)
        print_examples(examples)
        result = run(args)
        result["example_scenes"] = examples
        result["whole_commands"] = commands
        print_table(result)
    if args.json:
        with atomic_write(args.json) as fh:
            json.dump(result, fh, indent=2, allow_nan=False)
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
