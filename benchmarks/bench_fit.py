"""Benchmark: `romkit fit` as a user runs it, against `romkit info` on the same take.

Run: ``python benchmarks/bench_fit.py [--scales 1 4 16] [--big-frames 1000000] [--json OUT]``.

Whole commands, cold start included, each a fresh process; CPU time (user + system) and
peak memory of that process from ``os.wait4``. The baseline is ``romkit info`` on the same
take, measured in the same run. The take (``cmu/01_01.bvh``) is tiled at the text level
into temporary BVH files of 4x and 16x its frames (its inserted T-pose frame 0 once, then
frames 1.. repeated) and, with ``--big-frames``, of about that many frames. ``--jobs 2``
is timed against ``--jobs 1`` on the take (wall time). Each command runs ``--repeats``
times (3), in interleaved rounds, and the minimum CPU and wall times are reported (the
big take runs once). The peak RSS of the ~1e6-frame
fit (``--big-frames``) has the target 2 GB. Commands run with bytecode caching on
(`benchmarks/_env.py`), as an installed romkit does. Per-stage CPU figures (read + angles
+ statistics, densities with their bandwidth choice, limits) come from one in-process
`fit_takes` per take, whose limits are compared with those recorded before the fast fit
(`benchmarks/fit_baseline.json`, written by the code of commit 9df02c2 with its defaults).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _env import command_env

HERE = Path(__file__).resolve().parent
REPO = HERE.parent


def tiled_bvh(src: Path, factor: float, out: Path) -> int:
    """Write `src` with its frames 1.. repeated to ``factor`` times the frames; returns frames."""
    lines = src.read_text().splitlines()
    at = next(i for i, line in enumerate(lines) if line.strip().startswith("Frames:"))
    frames = lines[at + 2 :]
    frames = [f for f in frames if f.strip()]
    body = frames[1:]
    n = max(1, round(factor * len(frames))) - 1
    reps, rest = divmod(n, len(body))
    with out.open("w") as fh:
        fh.write("\n".join(lines[:at]) + f"\nFrames: {n + 1}\n" + lines[at + 1] + "\n")
        fh.write(frames[0] + "\n")
        for _ in range(reps):
            fh.write("\n".join(body) + "\n")
        if rest:
            fh.write("\n".join(body[:rest]) + "\n")
    return n + 1


def run(argv: list[str]) -> dict:
    """One command in a fresh process: CPU s, wall s, peak RSS MB, exit status."""
    t0 = time.perf_counter()
    p = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, cwd=REPO,
                         env=command_env())  # fmt: skip
    _, status, ru = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    err = p.stderr.read().decode(errors="replace")[-500:] if p.stderr else ""
    p.returncode = os.waitstatus_to_exitcode(status)
    return {"cpu_s": ru.ru_utime + ru.ru_stime, "wall_s": wall, "peak_mb": ru.ru_maxrss / 1024.0,
            "rc": p.returncode, "stderr": err if p.returncode else ""}  # fmt: skip


STAGES = r"""
import json, sys, time, warnings
import romkit.rom.fitting as F, romkit.rom.limits as LIM
t = {}
def wrap(mod, name, key):
    f = getattr(mod, name)
    def g(*a, **k):
        t0 = time.process_time(); r = f(*a, **k); t[key] = time.process_time() - t0; return r
    setattr(mod, name, g)
wrap(F, "_map", "read_angles_stats")
angles_seen = []
est = LIM.estimate_limits
def timed_limits(V, *a, **k):
    angles_seen.append(V); t0 = time.process_time(); r = est(V, *a, **k)
    t["limits"] = time.process_time() - t0; return r
LIM.estimate_limits = timed_limits  # RomModel.fit imports it from there when fitting
t0 = time.process_time()
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    m = F.fit_takes([sys.argv[1]]).model
t["reduce_total"] = time.process_time() - t0 - t["read_angles_stats"]
t["densities"] = t["reduce_total"] - t["limits"]
def limits(L):
    return {"lower": L.lower.tolist(), "upper": L.upper.tolist(), "names": list(L.names),
            "lower_interval": L.lower_interval.tolist(),
            "upper_interval": L.upper_interval.tolist(), "converged": L.converged.tolist()}
# the old defaults' data: a seeded subset of 3000 samples (same subset for the same seed)
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    sub = est(angles_seen[0], max_samples=3000, random_state=0)
print(json.dumps({"stages": t, **limits(m.limits), "subset_3000": limits(sub),
    "bandwidths": {j: [d.bandwidth_, d.twist_bandwidth_] for j, d in m.densities_.items()},
    "warnings": [str(w.message)[:200] for w in caught]}))
"""


def stages(python: str, take: Path) -> dict:
    out = subprocess.run([python, "-c", STAGES, str(take)], capture_output=True, text=True,
                         cwd=REPO, check=True)  # fmt: skip
    return json.loads(out.stdout.strip().splitlines()[-1])


def compare_limits(new: dict, old: dict) -> list[str]:
    """Rows: per angle, new median and old 95% interval (degrees), inside or not."""
    rows = []
    for i, name in enumerate(new["names"]):
        for side in ("lower", "upper"):
            v = np.degrees(new[side][i])
            lo, hi = np.degrees(old[f"{side}_interval"][i])
            ok = lo - 1e-9 <= v <= hi + 1e-9
            rows.append((name, side, v, lo, hi, ok))
    return rows


def summarise(res: dict, old: dict) -> None:
    """Print the per-stage figures, the limits' comparison and the targets; sets res['targets']."""
    c = res["commands"]
    base = c["info"]["cpu_s"]
    for label, st in res["stages"].items():
        s = st["stages"]
        was = old.get(label, {}).get("cpu_s", {})
        print(f"stages of fit_takes on {label} (CPU s, in-process): read+angles+stats "
              f"{s['read_angles_stats']:.2f}, densities {s['densities']:.2f} "
              f"(before: {was.get('densities', float('nan')):.2f}), limits {s['limits']:.2f} "
              f"(before: {was.get('limits', float('nan')):.2f})")  # fmt: skip
    r1 = c["fit 1x"]["cpu_s"] / base
    targets = {"fit 1x <= 10x info (CPU)": (r1, r1 <= 10.0)}
    if "fit 16x" in c:
        r16 = c["fit 16x"]["cpu_s"] / c["fit 1x"]["cpu_s"]
        targets["fit 16x <= 3x fit 1x (CPU)"] = (r16, r16 <= 3.0)
    big = [k for k in c if k.endswith(" frames")]
    for k in big:
        mb = c[k]["peak_mb"]
        targets[f"{k}: peak RSS <= 2048 MB"] = (mb, mb <= 2048.0 and c[k]["rc"] == 0)
    rj = c["fit 1x --jobs 2"]["wall_s"] / c["fit 1x"]["wall_s"]
    targets["--jobs 2 faster than --jobs 1 (wall ratio)"] = (rj, rj < 1.0)
    n_in = n_all = 0
    for label, st in res["stages"].items():
        if label not in old:
            continue
        # like with like: the old code on the same data as the new default (all samples),
        # and the new code on the old defaults' data (the seeded 3000-sample subset)
        pairs = [("subset of 3000 samples", st["subset_3000"], old[label])]
        if "all_samples" in old[label]:
            pairs.insert(0, ("all samples", st, old[label]["all_samples"]))
        for what, a, b in pairs:
            rows = compare_limits(a, b)
            inside = sum(r[-1] for r in rows)
            n_in, n_all = n_in + inside, n_all + len(rows)
            print(f"limits on {label}, {what}: {inside}/{len(rows)} new medians inside the old "
                  "95% intervals")  # fmt: skip
            for name, side, v, lo, hi, ok in rows:
                if not ok:
                    print(f"  outside: {name} {side} {v:.2f} deg, old [{lo:.2f}, {hi:.2f}]")
        # for information (not a target: different data): the new default against the old's
        rows = compare_limits(st, old[label])
        print(f"limits on {label}, new default (all samples) against the old default (subset):"
              f" {sum(r[-1] for r in rows)}/{len(rows)} inside"
              + "".join(f"; outside: {r[0]} {r[1]} {r[2]:.2f} deg, old [{r[3]:.2f}, {r[4]:.2f}]"
                        for r in rows if not r[-1]))  # fmt: skip
        print(f"bandwidths on {label} (kappa, nu) now {st['bandwidths']}, before "
              f"{old[label].get('bandwidths')}")  # fmt: skip
    frac = n_in / max(n_all, 1)
    targets["limits inside the old 95% intervals (fraction)"] = (frac, n_in == n_all)
    for name, (v, ok) in targets.items():
        print(f"target {name}: {v:.2f} {'PASS' if ok else 'FAIL'}")
    res["targets"] = {k: {"value": float(v), "pass": bool(ok)} for k, (v, ok) in targets.items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mocap", type=Path, default=REPO.parent / "shared" / "mocap")
    ap.add_argument("--take", default="cmu/01_01.bvh")
    ap.add_argument("--scales", type=float, nargs="+", default=[1, 4, 16])
    ap.add_argument("--big-frames", type=int, default=0, help="also fit ~this many frames")
    ap.add_argument("--baseline", type=Path, default=HERE / "fit_baseline.json")
    ap.add_argument("--json", metavar="OUT")
    ap.add_argument("--repeats", type=int, default=3,
                    help="interleaved runs of each command; the minimum is reported")  # fmt: skip
    args = ap.parse_args()
    romkit = str(Path(sys.executable).with_name("romkit"))
    take = args.mocap / args.take
    old = json.loads(args.baseline.read_text()) if args.baseline.exists() else {}
    res: dict = {"commands": {}}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        files = {}
        for k in args.scales:
            files[k] = take if k == 1 else tmp / f"x{k:g}.bvh"
            if k != 1:
                tiled_bvh(take, k, files[k])
        if args.big_frames:
            n0 = sum(1 for _ in take.open()) - 1
            files["big"] = tmp / "big.bvh"
            tiled_bvh(take, args.big_frames / max(n0, 1), files["big"])
        cmds = {"info": [romkit, "info", str(take)]}
        for k, f in files.items():
            label = f"fit {k:g}x" if k != "big" else f"fit {args.big_frames:.0e} frames"
            cmds[label] = [romkit, "fit", str(f), "-o", str(tmp / "m.npz"), "--quiet"]
        cmds["fit 1x --jobs 2"] = [*cmds["fit 1x"], "--jobs", "2"]
        # fill the bytecode cache (benchmarks/_env.py) before anything is timed
        warm = "import romkit.cli, romkit.rom.fitting, romkit.rom.report, romkit.io.reader"
        subprocess.run([sys.executable, "-c", warm], env=command_env(), cwd=REPO, check=True)
        run(cmds["info"])
        order = ["info", "fit 1x", "fit 1x --jobs 2"] + [c for c in cmds if c not in
                 ("info", "fit 1x", "fit 1x --jobs 2")]  # fmt: skip
        print(f"{'command (' + args.take + ')':34s} {'CPU s':>8s} {'wall s':>8s} "
              f"{'peak MB':>8s} {'CPU / info':>10s}", flush=True)  # fmt: skip
        runs: dict[str, list[dict]] = {name: [] for name in order}
        for _ in range(args.repeats):  # interleaved rounds: a slow spell hits every command
            for name in order:
                if name.endswith(" frames") and runs[name]:
                    continue  # the big take's memory is measured once
                (tmp / "m.npz").unlink(missing_ok=True)
                runs[name].append(run(cmds[name]))
        for name in order:
            r = res["commands"][name] = min(runs[name], key=lambda r: r["cpu_s"])
            r = dict(r, wall_s=min(x["wall_s"] for x in runs[name]))  # each figure's minimum
            r["cpu_s_runs"] = [x["cpu_s"] for x in runs[name]]
            r["wall_s_runs"] = [x["wall_s"] for x in runs[name]]
            res["commands"][name] = r
            flag = "" if r["rc"] == 0 else f"  [exit {r['rc']}] {r['stderr'][-200:]}"
            print(
                f"romkit {name:27s} {r['cpu_s']:8.2f} {r['wall_s']:8.2f} {r['peak_mb']:8.0f} "
                f"{r['cpu_s'] / res['commands']['info']['cpu_s']:10.2f}{flag}",
                flush=True,
            )
        res["stages"] = {"cmu/01_01": stages(sys.executable, take),
                         "synth_arm_a": stages(sys.executable, REPO / "mocap_samples" /
                                               "synth_arm_a.bvh")}  # fmt: skip
    summarise(res, old)
    if args.json:
        sys.path.insert(0, str(REPO))
        from romkit.io.atomic import atomic_write

        with atomic_write(args.json) as fh:
            json.dump(res, fh, indent=2)


if __name__ == "__main__":
    main()
