"""Validation against real motion: predict each frame's swivel angle from its wrist pose.

Run: ``python benchmarks/validate_swivel.py [--quick] [--json OUT] [--markdown PAGE]``
(``--markdown docs/validation.md`` rewrites the validation page).

For every arm-rich take in ``../shared/mocap`` (``--mocap DIR``) and each of its arm-rich
arms, every kept frame's recorded wrist pose (hand rotation and wrist position, in the arm
model's frame) is given to romkit's swivel search (`romkit.posture.swivel.search_swivel`,
``method="robust"``), which returns the swivel angle of least total naturalness cost
within the JARM 1995 limits. The prediction is compared with the swivel angle of the
recorded elbow. The learnt density term uses a ROM model fitted on the *other* takes
(leave one take out); the cost weights are tuned on the training takes of each fold only
(their density models leave out the training take scored too), and the tuned weights
are scored on the held-out take.

Takes: the candidates of `CANDIDATES` are screened by elbow flexion range (an arm is
arm-rich when its 5th-95th percentile elbow flexion spans at least `MIN_FLEXION_RANGE`
degrees over at least `MIN_FRAMES` frames); ``cmu/01_01.amc`` is the same take as
``cmu/01_01.bvh`` and is not counted twice. Frames: CMU's inserted T-pose frame is
dropped, frames whose recorded elbow is within 5 cm of the shoulder-wrist axis are left
out (the swivel angle means little there), and the rest are subsampled (every
`STRIDE`-th frame, at most `--max-frames` per arm).

Frames with no swivel angle inside the JARM limits (their wrist pose cannot be reached
within them, e.g. louise's wrist radial deviation beyond JARM's 25 deg) are searched in
the physical domain of the angles instead, with the same cost; their share is reported.

Gravity: the potential-energy term uses each frame's recorded world up direction (the
trunk's lean), see `romkit.posture.swivel_predict`; ``--gravity thorax`` treats the trunk as
upright.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import platform
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from romkit.arm import NaturalnessCost, WristPose, solve_ik
from romkit.arm.costs import density_cost
from romkit.arm.score import DEFAULT_WEIGHTS
from romkit.io.atomic import atomic_write
from romkit.io.reader import read_motion
from romkit.posture.swivel_predict import (
    GRAVITY_MODES,
    RecordedSwivel,
    arms_by_gravity,
    physical_limits,
    predict_swivel,
    recorded_swivel,
    swivel_error_degrees,
)
from romkit.rom import fit_takes, inserted_tpose_frames, jarm_1995_limits

REPO = Path(__file__).resolve().parents[1]
DEFAULT_MOCAP = REPO.parent / "shared" / "mocap"

#: Real takes screened, in report order.
CANDIDATES = (
    "optitrack/louise.bvh",
    "cmu/01_01.bvh",
    "cmu/11_01.amc",
    "mixamo/mocapbank.bvh",
    "optitrack/walk.bvh",
    "cmu/12_01_walk.bvh",
    "optitrack/milad.bvh",
    "mixamo/freebvh_mixamo.bvh",
)
#: Files that are another candidate's take in another format (not counted twice).
DUPLICATES = {"cmu/01_01.amc": "cmu/01_01.bvh"}
QUICK_TAKES = ("optitrack/louise.bvh", "cmu/01_01.bvh", "mixamo/mocapbank.bvh")
SIDES = ("left", "right")
MIN_FLEXION_RANGE = 40.0  # degrees, 5th-95th percentile of elbow flexion
MIN_FRAMES = 200
MIN_RADIUS = 0.05  # metres: elbow off the shoulder-wrist axis
STRIDE = 4
MAX_FRAMES = 750
N_GRID = 720  # swivel samples per turn for the tuning grid (0.5 deg)

#: Tuning grid (displacement fixed at 1).
GRID_POTENTIAL = (0.0, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0)
GRID_DISCOMFORT = (0.0, 0.1, 1.0, 10.0)
GRID_DENSITY = (0.0, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0)
GRID_PRESET = ("marler2009", "seed")
QUICK_GRID = ((0.0, 0.1, 1.0), (0.0, 1.0), (0.0, 0.01, 0.1), ("marler2009", "seed"))

DISPLACEMENT_ONLY = {"displacement": 1.0, "potential": 0.0, "discomfort": 0.0}
NO_DENSITY = {k: v for k, v in DEFAULT_WEIGHTS.items() if k != "density"}

#: Methods of the table: (key, label, weights or None for constant, preset, density?)
METHODS = (
    ("constant", "constant phi (training median)", None, None, False),
    ("displacement", "displacement only", DISPLACEMENT_ONLY, "marler2009", False),
    (
        "default_nodens_marler",
        "default weights, no density, marler2009",
        NO_DENSITY,
        "marler2009",
        False,
    ),
    ("default_nodens_seed", "default weights, no density, seed", NO_DENSITY, "seed", False),
    (
        "default_marler",
        "default weights + density, marler2009 (romkit default)",
        DEFAULT_WEIGHTS,
        "marler2009",
        True,
    ),
    ("default_seed", "default weights + density, seed", DEFAULT_WEIGHTS, "seed", True),
    ("tuned", "tuned on training takes (per fold)", "tuned", "tuned", True),
)


# --------------------------------------------------------------------------- takes
def screen(mocap: Path, rels: tuple[str, ...]) -> list[dict]:
    """Elbow flexion range and frame counts of each candidate arm; which are arm-rich."""
    from romkit.arm.take import arm_angles_from_motion, arm_rig_from_motion

    out = []
    for rel in rels:
        path = mocap / rel
        row = {"take": rel, "present": path.exists(), "arms": {}}
        if rel in DUPLICATES:
            row["duplicate_of"] = DUPLICATES[rel]
        if not path.exists():
            out.append(row)
            continue
        m = read_motion(path)
        tpose = inserted_tpose_frames(m)
        keep = np.setdiff1d(np.arange(m.n_frames), tpose)
        row.update(n_frames=int(m.n_frames), tpose_frames=[int(f) for f in tpose])
        for side in SIDES:
            v3 = np.degrees(arm_angles_from_motion(m, side, rig=arm_rig_from_motion(m, side))[:, 3])
            v3 = v3[keep]
            p5, p95 = np.percentile(v3, [5, 95])
            rich = bool(p95 - p5 >= MIN_FLEXION_RANGE and keep.size >= MIN_FRAMES)
            row["arms"][side] = {
                "flexion_p5": float(p5),
                "flexion_p95": float(p95),
                "arm_rich": rich and rel not in DUPLICATES,
            }
        out.append(row)
    return out


def load_arm(mocap: Path, rel: str, side: str, max_frames: int) -> tuple[RecordedSwivel, dict]:
    m = read_motion(mocap / rel)
    tpose = inserted_tpose_frames(m)
    keep = np.setdiff1d(np.arange(m.n_frames), tpose)
    rec = recorded_swivel(m, side, keep)
    off = np.flatnonzero(rec.radius >= MIN_RADIUS)
    stride = max(STRIDE, math.ceil(off.size / max_frames))
    rec = rec.subset(off[::stride])
    info = {
        "frames_after_tpose": int(keep.size),
        "frames_off_axis": int(off.size),
        "stride": int(stride),
        "frames_used": int(rec.phi.size),
        "trunk_tilt_median_deg": float(
            np.degrees(np.median(np.arccos(np.clip(rec.up @ rec.arm.thorax[:, 1], -1.0, 1.0))))
        ),
        "fps": float(1.0 / m.frame_time) if getattr(m, "frame_time", 0) else None,
    }
    return rec, info


# --------------------------------------------------------------------------- fits
def _fit(paths: tuple[str, ...], sides: tuple[tuple[str, ...], ...]):
    return fit_takes(list(paths), sides_per_take=list(sides), limits=False).model


def fit_models(mocap: Path, takes: dict[str, tuple[str, ...]], jobs: int) -> dict:
    """Density models leaving out one take (outer) and each pair of takes (inner)."""
    names = list(takes)
    excl = [frozenset([k]) for k in names] + [
        frozenset(p) for p in itertools.combinations(names, 2)
    ]
    excl = [e for e in excl if len(names) - len(e) >= 1]
    jobs_args = []
    for e in excl:
        rest = tuple(t for t in names if t not in e)
        jobs_args.append((e, tuple(str(mocap / t) for t in rest), tuple(takes[t] for t in rest)))
    models = {}
    if jobs <= 1:
        for e, p, s in jobs_args:
            models[e] = _fit(p, s)
    else:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            futs = {e: pool.submit(_fit, p, s) for e, p, s in jobs_args}
            for e, f in futs.items():
                models[e] = f.result()
    return models


# --------------------------------------------------------------------------- grid
class ArmGrid:
    """Cost terms of one arm's frames on a grid of swivel angles (for tuning)."""

    def __init__(self, rec: RecordedSwivel, gravity: str, n: int = N_GRID) -> None:
        self.phi = -np.pi + (2 * np.pi / n) * np.arange(n)
        lim = jarm_1995_limits()
        m = rec.phi.size
        shape = (m, n)
        self.terms = {k: np.zeros(shape, np.float32) for k in ("displacement", "potential")}
        self.terms["discomfort:marler2009"] = np.zeros(shape, np.float32)
        self.terms["discomfort:seed"] = np.zeros(shape, np.float32)
        angles = np.zeros((m, n, 7))
        for idx, arm in arms_by_gravity(rec, gravity):
            pose = WristPose(rec.pose.rotation[idx, None], rec.pose.position[idx, None])
            v = solve_ik(arm, pose, self.phi).angles
            angles[idx] = v
            for preset in ("marler2009", "seed"):
                t = NaturalnessCost(arm, lim, DISPLACEMENT_ONLY, preset=preset).terms(v)
                self.terms[f"discomfort:{preset}"][idx] = t["discomfort"]
            self.terms["displacement"][idx] = t["displacement"]
            self.terms["potential"][idx] = t["potential"]
        self.inside = lim.contains(angles)
        none = ~self.inside.any(axis=1)
        self.inside[none] = True  # relaxed box: every IK posture is in the physical domain
        self.penalty = np.where(self.inside, 0.0, np.inf).astype(np.float32)
        self._angles = angles
        self.density: dict[frozenset, np.ndarray] = {}
        self.recorded = rec.phi

    def add_density(self, key: frozenset, model) -> None:
        """Eq. 5 with `NaturalnessCost`'s defaults (capped, s = c = 100)."""
        self.density[key] = density_cost(self._angles, model).astype(np.float32)

    def drop_angles(self) -> None:
        self._angles = None

    def errors(self, w: tuple[float, float, float, str], key: frozenset | None) -> np.ndarray:
        pot, dis, den, preset = w
        total = self.terms["displacement"] + self.penalty
        if pot:
            total = total + np.float32(pot) * self.terms["potential"]
        if dis:
            total = total + np.float32(dis) * self.terms[f"discomfort:{preset}"]
        if den:
            total = total + np.float32(den) * self.density[key]
        k = np.argmin(total, axis=1)
        return swivel_error_degrees(self.phi[k], self.recorded)


# --------------------------------------------------------------------------- metrics
def metrics(rec: RecordedSwivel, phi: np.ndarray, elbow: np.ndarray, relaxed=None) -> dict:
    e = swivel_error_degrees(phi, rec.phi)
    d = np.linalg.norm(elbow - rec.elbow, axis=-1) * 100.0
    out = {
        "n": int(e.size),
        "median_deg": float(np.median(e)),
        "p90_deg": float(np.percentile(e, 90)),
        "rms_deg": float(np.sqrt(np.mean(e * e))),
        "median_cm": float(np.median(d)),
        "p90_cm": float(np.percentile(d, 90)),
        "relaxed_share": float(np.mean(relaxed)) if relaxed is not None else 0.0,
    }
    return out, e, d


def circular_median(phi: np.ndarray) -> float:
    c = math.atan2(float(np.mean(np.sin(phi))), float(np.mean(np.cos(phi))))
    d = (phi - c + np.pi) % (2 * np.pi) - np.pi
    return float((c + np.median(d) + np.pi) % (2 * np.pi) - np.pi)


def wdict(w: tuple[float, float, float, str]) -> dict:
    return {
        "displacement": 1.0,
        "potential": w[0],
        "discomfort": w[1],
        "density": w[2],
        "preset": w[3],
    }


def wlabel(w: tuple[float, float, float, str]) -> str:
    return f"pot {w[0]:g}, disc {w[1]:g} ({w[3]}), dens {w[2]:g}"


# --------------------------------------------------------------------------- run
def run(args: argparse.Namespace) -> dict:
    t_start = time.perf_counter()
    mocap = Path(args.mocap)
    if not (mocap / "SOURCES.md").exists() and not mocap.is_dir():
        sys.exit(f"real mocap files not found at {mocap} (use --mocap DIR)")
    rels = QUICK_TAKES if args.quick else CANDIDATES
    screening = screen(mocap, rels)
    takes = {
        r["take"]: tuple(s for s in SIDES if r["arms"][s]["arm_rich"])
        for r in screening
        if r["present"] and any(a["arm_rich"] for a in r["arms"].values())
    }
    if len(takes) < 2:
        sys.exit(f"need at least two arm-rich takes for leave-one-take-out, got {list(takes)}")
    print("arm-rich takes:", ", ".join(f"{t} ({'/'.join(s)})" for t, s in takes.items()))

    t0 = time.perf_counter()
    models = fit_models(mocap, takes, args.jobs)
    t_fit = time.perf_counter() - t0
    print(f"fitted {len(models)} density models in {t_fit:.0f} s")

    lim = jarm_1995_limits()
    relaxed = physical_limits()
    arms: dict[tuple[str, str], RecordedSwivel] = {}
    infos = {}
    grids: dict[tuple[str, str], ArmGrid] = {}
    t0 = time.perf_counter()
    for take, sides in takes.items():
        for side in sides:
            rec, info = load_arm(mocap, take, side, args.max_frames)
            arms[take, side], infos[take, side] = rec, info
            g = ArmGrid(rec, args.gravity, args.grid_n)
            for e, model in models.items():
                if take in e:
                    g.add_density(e, model)
            g.drop_angles()
            grids[take, side] = g
            print(
                f"  {take} {side}: {info['frames_used']} frames (every {info['stride']}th of "
                f"{info['frames_off_axis']} off-axis)"
            )
    t_grid = time.perf_counter() - t0
    print(f"tuning grids in {t_grid:.0f} s")

    grid_axes = (
        QUICK_GRID if args.quick else (GRID_POTENTIAL, GRID_DISCOMFORT, GRID_DENSITY, GRID_PRESET)
    )
    combos = [w for w in itertools.product(*grid_axes) if not (w[1] == 0 and w[3] == "seed")]

    # ---- tuning: per fold, on the training takes only (inner density models)
    t0 = time.perf_counter()
    names = list(takes)
    chosen = {}
    train_scores = {}
    heldout_grid = {w: {} for w in combos}  # every combo scored on every held-out arm
    for k in names:
        scores = []
        for w in combos:
            meds = []
            for j in names:
                if j == k:
                    continue
                for side in takes[j]:
                    meds.append(np.median(grids[j, side].errors(w, frozenset([k, j]))))
            scores.append(float(np.mean(meds)))
        best = int(np.argmin(scores))
        chosen[k] = combos[best]
        train_scores[k] = scores[best]
        for w in combos:
            for side in takes[k]:
                heldout_grid[w][k, side] = float(
                    np.median(grids[k, side].errors(w, frozenset([k])))
                )
    t_tune = time.perf_counter() - t0
    print(f"tuned {len(combos)} weight sets x {len(names)} folds in {t_tune:.0f} s")
    for k in names:
        print(f"  fold {k}: {wlabel(chosen[k])} (training mean median {train_scores[k]:.2f} deg)")

    # ---- held-out evaluation with the exact search
    t0 = time.perf_counter()
    results: dict[str, dict] = {key: {} for key, *_ in METHODS}
    pooled = {key: ([], []) for key, *_ in METHODS}
    for k in names:
        model = models[frozenset([k])]
        train = np.concatenate([arms[j, s].phi for j in names if j != k for s in takes[j]])
        phi_c = circular_median(train)
        for side in takes[k]:
            rec = arms[k, side]
            for key, _label, weights, preset, dens in METHODS:
                if weights is None:
                    phi = np.full(rec.phi.shape, phi_c)
                    ik = solve_ik(rec.arm, rec.pose, phi)
                    res = (phi, ik.elbow, ~ik.reachable)
                else:
                    if weights == "tuned":
                        w = chosen[k]
                        weights_k, preset_k = wdict(w), w[3]
                        weights_k.pop("preset")
                    else:
                        weights_k, preset_k = dict(weights), preset
                    use_density = dens and weights_k.get("density", 0.0) != 0.0
                    if not use_density:
                        weights_k.pop("density", None)

                    def make_cost(
                        arm,
                        weights_k=weights_k,
                        preset_k=preset_k,
                        dens_k=(model if use_density else None),
                    ):
                        return NaturalnessCost(arm, lim, weights_k, preset=preset_k, density=dens_k)

                    p = predict_swivel(rec, make_cost, lim, relaxed=relaxed, gravity=args.gravity)
                    res = (p.phi, p.elbow, p.relaxed)
                m, e, d = metrics(rec, *res)
                if weights is None:
                    m["phi_deg"] = math.degrees(phi_c)
                    m["relaxed_share"] = 0.0
                results[key][f"{k}|{side}"] = m
                pooled[key][0].append(e)
                pooled[key][1].append(d)
    t_eval = time.perf_counter() - t0
    print(f"held-out search in {t_eval:.0f} s")

    summary = {}
    for key, *_ in METHODS:
        e = np.concatenate(pooled[key][0])
        d = np.concatenate(pooled[key][1])
        per = [r["median_deg"] for r in results[key].values()]
        summary[key] = {
            "n": int(e.size),
            "median_deg": float(np.median(e)),
            "p90_deg": float(np.percentile(e, 90)),
            "rms_deg": float(np.sqrt(np.mean(e * e))),
            "median_cm": float(np.median(d)),
            "p90_cm": float(np.percentile(d, 90)),
            "mean_of_arm_medians_deg": float(np.mean(per)),
        }

    # ---- which weights win on held-out takes (grid, outer densities)
    ranking = sorted(
        ((float(np.mean(list(v.values()))), w) for w, v in heldout_grid.items()),
        key=lambda x: x[0],
    )
    default_w = (
        DEFAULT_WEIGHTS["potential"],
        DEFAULT_WEIGHTS["discomfort"],
        DEFAULT_WEIGHTS["density"],
        "marler2009",
    )
    default_rank = next((i for i, (_, w) in enumerate(ranking) if w == default_w), None)

    out = {
        "benchmark": "validate_swivel",
        "quick": bool(args.quick),
        "gravity": args.gravity,
        "mocap": str(mocap),
        "limits": lim.source,
        "min_radius_m": MIN_RADIUS,
        "max_frames": args.max_frames,
        "grid_n": args.grid_n,
        "screening": screening,
        "takes": {t: list(s) for t, s in takes.items()},
        "frames": {f"{t}|{s}": v for (t, s), v in infos.items()},
        "methods": [{"key": k, "label": lab} for k, lab, *_ in METHODS],
        "results": results,
        "summary": summary,
        "chosen_weights": {k: wdict(w) for k, w in chosen.items()},
        "training_score_deg": train_scores,
        "heldout_ranking": [
            {"weights": wdict(w), "mean_of_arm_medians_deg": s} for s, w in ranking[:10]
        ],
        "default_weights_heldout_rank": default_rank,
        "default_weights_heldout_deg": (
            ranking[default_rank][0] if default_rank is not None else None
        ),
        "n_weight_sets": len(combos),
        "timing_s": {
            "fit": t_fit,
            "grid": t_grid,
            "tune": t_tune,
            "eval": t_eval,
            "total": time.perf_counter() - t_start,
        },
        "machine": {"python": platform.python_version(), "cpus": os.cpu_count()},
    }
    return out


# --------------------------------------------------------------------------- output
def _short(key: str) -> str:
    return {
        "constant": "const",
        "displacement": "disp",
        "default_nodens_marler": "def-nd-m",
        "default_nodens_seed": "def-nd-s",
        "default_marler": "def-m",
        "default_seed": "def-s",
        "tuned": "tuned",
    }[key]


def tables(res: dict, md: bool) -> str:
    keys = [m["key"] for m in res["methods"]]
    labels = {m["key"]: m["label"] for m in res["methods"]}
    lines = []

    def row(cells):
        if md:
            return "| " + " | ".join(cells) + " |"
        return "  ".join(f"{c:>13}" if i else f"{c:<34}" for i, c in enumerate(cells))

    arms = list(next(iter(res["results"].values())))
    for what, (a, b, unit) in (
        ("Swivel angle error, median / 90th percentile (deg)", ("median_deg", "p90_deg", "")),
        ("Elbow position error, median / 90th percentile (cm)", ("median_cm", "p90_cm", "")),
    ):
        del unit
        lines.append(f"**{what}**" if md else what)
        if md:
            lines.append("")
        head = ["take / arm (frames)", *[_short(k) for k in keys]]
        lines.append(row(head))
        if md:
            lines.append("|" + "|".join(["---"] + ["---:"] * len(keys)) + "|")
        for arm in arms:
            t, s = arm.split("|")
            n = res["results"][keys[0]][arm]["n"]
            cells = [f"{t} {s} ({n})"]
            for k in keys:
                r = res["results"][k][arm]
                cells.append(f"{r[a]:.1f} / {r[b]:.1f}")
            lines.append(row(cells))
        cells = ["all (pooled)"]
        for k in keys:
            r = res["summary"][k]
            cells.append(f"{r[a]:.1f} / {r[b]:.1f}")
        lines.append(row([f"**{c}**" if md else c for c in cells]))
        lines.append("")
    lines.append("**Pooled over all held-out frames**" if md else "Pooled over all held-out frames")
    if md:
        lines.append("")
    head = [
        "method",
        "median deg",
        "p90 deg",
        "RMS deg",
        "mean of arm medians",
        "median cm",
        "p90 cm",
    ]
    lines.append(row(head))
    if md:
        lines.append("|---|" + "---:|" * (len(head) - 1))
    for k in keys:
        r = res["summary"][k]
        lab = f"{_short(k)}: {labels[k]}" if md else _short(k)
        lines.append(
            row(
                [
                    lab,
                    f"{r['median_deg']:.1f}",
                    f"{r['p90_deg']:.1f}",
                    f"{r['rms_deg']:.1f}",
                    f"{r['mean_of_arm_medians_deg']:.1f}",
                    f"{r['median_cm']:.1f}",
                    f"{r['p90_cm']:.1f}",
                ]
            )
        )
    lines.append("")
    return "\n".join(lines)


def weights_text(res: dict, md: bool) -> str:
    lines = []
    b = "- " if md else "  "
    lines.append(
        "Weights chosen on the training takes of each fold "
        "(displacement 1; training score = mean of per-arm median errors):"
    )
    if md:
        lines.append("")
    for k, w in res["chosen_weights"].items():
        lines.append(
            f"{b}held out `{k}`: potential {w['potential']:g}, discomfort {w['discomfort']:g} "
            f"({w['preset']}), density {w['density']:g} "
            f"(training {res['training_score_deg'][k]:.2f} deg)"
        )
    lines.append("")
    lines.append(
        "Best weight sets on the held-out takes (tuning grid, 0.5 deg swivel "
        "resolution, mean of per-arm median errors; chosen with the held-out "
        "takes, so optimistic):"
    )
    if md:
        lines.append("")
    for r in res["heldout_ranking"][:5]:
        w = r["weights"]
        lines.append(
            f"{b}potential {w['potential']:g}, discomfort {w['discomfort']:g} ({w['preset']}), "
            f"density {w['density']:g}: {r['mean_of_arm_medians_deg']:.2f} deg"
        )
    top = res["heldout_ranking"][0]["weights"]["density"]
    edge = max(QUICK_GRID[2] if res["quick"] else GRID_DENSITY)
    if top == edge:
        lines.append(
            f"{b}note: the winning density weight ({top:g}) is the largest on the grid; "
            "larger ones are untested"
        )
    if res["default_weights_heldout_rank"] is not None:
        lines.append(
            f"{b}current DEFAULT_WEIGHTS (marler2009): rank "
            f"{res['default_weights_heldout_rank'] + 1} of {res['n_weight_sets']}, "
            f"{res['default_weights_heldout_deg']:.2f} deg"
        )
    lines.append("")
    return "\n".join(lines)


def print_report(res: dict) -> None:
    print()
    print(tables(res, md=False))
    for m in res["methods"]:
        print(f"  {_short(m['key']):>9}: {m['label']}")
    print()
    print(weights_text(res, md=False))
    relaxed = {a: r["relaxed_share"] for a, r in res["results"]["default_marler"].items()}
    print("share of frames searched in the relaxed box (no swivel angle inside JARM):")
    for a, s in relaxed.items():
        print(f"  {a}: {100 * s:.0f} %")
    print(f"\ntotal {res['timing_s']['total']:.0f} s")


def screening_table(res: dict) -> str:
    lines = [
        "| take | frames | inserted T-pose | elbow flexion p5-p95, left (deg) | "
        "right (deg) | used arms |",
        "|---|---:|---|---:|---:|---|",
    ]
    for r in res["screening"]:
        if not r["present"]:
            lines.append(f"| `{r['take']}` | absent | | | | |")
            continue
        a = r["arms"]
        used = res["takes"].get(r["take"])
        note = (
            "/".join(used)
            if used
            else (f"same take as `{r['duplicate_of']}`" if "duplicate_of" in r else "not arm-rich")
        )
        lines.append(
            f"| `{r['take']}` | {r['n_frames']} | {r['tpose_frames'] or '-'} | "
            f"{a['left']['flexion_p5']:.0f}-{a['left']['flexion_p95']:.0f} | "
            f"{a['right']['flexion_p5']:.0f}-{a['right']['flexion_p95']:.0f} | {note} |"
        )
    return "\n".join(lines)


def frames_table(res: dict) -> str:
    lines = [
        "| take / arm | frames (no T-pose) | elbow >= 5 cm off axis | stride | used | "
        "no swivel angle inside JARM | trunk tilt, median (deg) |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for a, f in res["frames"].items():
        rel = res["results"]["default_marler"][a]["relaxed_share"]
        t = f.get("trunk_tilt_median_deg")
        tilt = "-" if t is None else f"{t:.0f}"
        lines.append(
            f"| {a.replace('|', ' ')} | {f['frames_after_tpose']} | {f['frames_off_axis']} | "
            f"{f['stride']} | {f['frames_used']} | {100 * rel:.0f} % | {tilt} |"
        )
    return "\n".join(lines)


def published_table(res: dict) -> str:
    s = res["summary"]

    def ours(key: str) -> str:
        r = s[key]
        return f"median {r['median_deg']:.1f}, p90 {r['p90_deg']:.1f}, RMS {r['rms_deg']:.1f} deg"

    loto = "the takes above, leave one take out"
    rows = [
        ("predictor", "data", "swivel error"),
        (
            "Kim et al. 2012 (palm towards the head)",
            "their own reaching tasks, motion capture",
            'near 5 deg (reported "less than 5 deg")',
        ),
        ("Zanchettin et al. 2013", "their own recorded arm motions", "RMS under 6 deg"),
        ("romkit default (`def-m`), this page", loto, ours("default_marler")),
        ("romkit tuned per fold (`tuned`), this page", loto, ours("tuned")),
        ("constant `phi` (`const`), this page", loto, ours("constant")),
    ]
    lines = ["| " + " | ".join(r) + " |" for r in rows]
    lines.insert(1, "|---|---|---|")
    return "\n".join(lines)


PAGE_TEMPLATE = """# Validation against real motion

*This page is written by `benchmarks/validate_swivel.py --markdown docs/validation.md`
({mode}, gravity `{gravity}`, {total:.0f} s on {cpus} CPUs); edit the script, not the page.*

## What is measured

The swivel angle `phi` is the one degree of freedom the wrist pose leaves to the arm: the
rotation of the elbow about the shoulder-wrist axis (`romkit.arm.ik`). romkit picks it by
minimising the naturalness cost (`romkit.posture.swivel.search_swivel`, `method="robust"`)
within the joint limits. Here that choice is compared with what people did: for every kept
frame of real takes, the recorded wrist pose (hand rotation and wrist position, expressed in
the arm model's frame, the trunk's motion removed) is given to the search, and the predicted
`phi` and elbow are compared with the recorded ones.

- **Leave one take out.** The learnt density term uses a ROM model
  (`romkit.rom.fit_takes(..., limits=False)`) fitted on the other takes only. The constant
  baseline is the (circular) median recorded `phi` of the other takes.
- **Tuning on training takes only.** For each held-out take, the weights of potential energy,
  discomfort (and its preset) and density (displacement fixed at 1) are chosen on a grid of
  {n_sets} sets by the mean, over the training takes' arms, of the median swivel error; each
  training take is scored with a density fitted without it (and without the held-out take).
  The grid search evaluates `phi` every {grid_deg:g} deg; the held-out numbers below come
  from the exact search.
- **Frames.** CMU's inserted T-pose frame is dropped; frames whose recorded elbow is less than
  5 cm from the shoulder-wrist axis are left out (there `phi` is ill-defined and any answer
  puts the elbow within a few cm); the rest are subsampled to at most {max_frames} per arm.
  Errors are absolute and wrapped (deg); the elbow error is the distance between the
  predicted and recorded elbow (cm).
- **Limits.** JARM 1995. A frame whose wrist pose cannot be reached with every angle inside
  them (no feasible `phi`) is searched in the physical domain of the angles instead, with the
  same cost (its discomfort term then sits outside the range it was built for). Their share is
  in the frames table.
- **Gravity.** {gravity_text}

## Takes

An arm is used when its elbow flexion spans at least {min_flex:g} deg between its 5th and
95th percentiles (over at least {min_frames} frames): an arm that barely bends has an elbow
near the shoulder-wrist axis most of the time and tells little about the swivel choice.

{screening}

{frames}

## Results (held-out takes)

Columns: `const` constant `phi`; `disp` displacement only; `def-nd-m` / `def-nd-s` the default
weights without the density term, discomfort preset marler2009 / seed; `def-m` / `def-s`
the default weights with the density (`romkit.arm.score.DEFAULT_WEIGHTS` = {defaults});
`tuned` the weights tuned on the training takes of each fold.

{summary}

{tables}
{weights}
## Published figures

{published}

- H. Kim, L. M. Miller, N. Byl, G. M. Abrams, J. Rosen, "Redundancy resolution of the human
  arm and an upper limb exoskeleton", IEEE Trans. Biomed. Eng. 59(6):1770-1779, 2012,
  doi:10.1109/TBME.2012.2194489.
- A. M. Zanchettin, L. Bascetta, P. Rocco, "Achieving humanlike motion: resolving redundancy
  for anthropomorphic industrial manipulators", IEEE Robot. Autom. Mag. 20(4):131-138, 2013,
  doi:10.1109/MRA.2013.2283650.

Their figures are on different data, subjects and tasks (their own laboratory recordings,
largely reaching), with their own arm models and swivel references, so they are not a
like-for-like comparison: they say what a predictor designed for such motions achieves on
its authors' data, not what it would achieve on these takes (nor what romkit's cost would
achieve on theirs).

## What the numbers mean

- The constant baseline is what a predictor that ignores the wrist pose gets; a cost is
  only useful where it beats it. The spread of recorded `phi` within one take (tens of
  degrees) is what any predictor has to explain.
- An error of `d` degrees moves the elbow by `2 r sin(d / 2)`, `r` the elbow's distance from
  the shoulder-wrist axis (5 cm to about 30 cm here): 10 deg is 1-5 cm.
- The 90th percentile shows the tail: frames where the cost's minimum lies on another branch
  of the swivel circle than the recorded one.

## What the validation does not show

- **Few subjects and takes.** {n_takes} takes from different sources (CMU, OptiTrack,
  mocapbank), each arm a few hundred frames; the numbers have a wide uncertainty and the
  per-fold tuning chooses among weight sets whose scores differ by less than that.
- **Skeleton-fitted joints, not bone markers.** The joint centres are the exporters' (CMU,
  OptiTrack, Mixamo skeletons): joint-centre errors and the rigs' rest-pose assumptions
  (`romkit.arm.take`) can bias the recorded `phi` itself; by how much is not measured here.
- **Frame by frame.** Each frame is predicted from its own wrist pose alone; predictors that
  use the motion's history (the previous frame's posture) are not tested.
- **The tuning is on the same kind of data.** Weights that win here need not win on grasping
  scenes, which is what the cost is used for; the best weight sets *on the held-out takes*
  are optimistic (chosen with those takes).
- **The relaxed frames.** Frames outside the JARM limits are scored with a cost whose
  discomfort is outside its range; they are reported, not dropped.
"""


def summary_text(res: dict) -> str:
    """A few sentences read off the results."""
    s = res["summary"]
    label = {m["key"]: m["label"] for m in res["methods"]}
    best = min(s, key=lambda k: s[k]["median_deg"])
    d, t, c = s["default_marler"], s["tuned"], s["constant"]
    out = [
        f"Pooled over all held-out frames, the lowest median swivel error is `{_short(best)}` "
        f"({label[best]}): {s[best]['median_deg']:.1f} deg. romkit's default cost gives "
        f"{d['median_deg']:.1f} deg (p90 {d['p90_deg']:.1f}, RMS {d['rms_deg']:.1f}) against "
        f"{c['median_deg']:.1f} deg for a constant `phi`; the weights tuned per fold on the "
        f"training takes give {t['median_deg']:.1f} deg on the held-out takes "
        f"({'better' if t['median_deg'] < d['median_deg'] else 'not better'} than the "
        "defaults). The published predictors below report errors near 5 deg and an RMS "
        "under 6 deg, on other data."
    ]
    r = res["heldout_ranking"][0]["weights"]
    rank = res["default_weights_heldout_rank"]
    if rank is not None:
        out.append(
            f"On the tuning grid, the weight set that wins on the held-out takes is potential "
            f"{r['potential']:g}, discomfort {r['discomfort']:g} ({r['preset']}), density "
            f"{r['density']:g} ({res['heldout_ranking'][0]['mean_of_arm_medians_deg']:.2f} deg, "
            f"mean of per-arm medians) against {res['default_weights_heldout_deg']:.2f} deg for "
            f"the current `DEFAULT_WEIGHTS` (rank {rank + 1} of {res['n_weight_sets']})."
        )
    return " ".join(out)


def markdown_page(res: dict) -> str:
    """The whole docs/validation.md page."""
    gravity_text = (
        "The potential-energy term uses each frame's recorded world up direction seen "
        "from the thorax (the trunk leans, and the arm's potential energy depends on where "
        "gravity points), frames grouped by up direction within about 4 deg "
        "(`romkit.posture.swivel_predict`). `--gravity thorax` takes the trunk as upright "
        "instead, as `romkit score` does."
        if res["gravity"] == "recorded"
        else "The potential-energy term takes the trunk as upright (thorax up = world up), "
        "as `romkit score` does."
    )
    return PAGE_TEMPLATE.format(
        mode="quick run" if res["quick"] else "full run",
        gravity=res["gravity"],
        total=res["timing_s"]["total"],
        cpus=res["machine"]["cpus"],
        n_sets=res["n_weight_sets"],
        grid_deg=360.0 / res["grid_n"],
        max_frames=res["max_frames"],
        gravity_text=gravity_text,
        min_flex=MIN_FLEXION_RANGE,
        min_frames=MIN_FRAMES,
        screening=screening_table(res),
        frames=frames_table(res),
        defaults=", ".join(f"{k} {v:g}" for k, v in DEFAULT_WEIGHTS.items()),
        tables=tables(res, md=True),
        weights=weights_text(res, md=True),
        n_takes=len(res["takes"]),
        published=published_table(res),
        summary=summary_text(res),
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--mocap", default=str(DEFAULT_MOCAP), help="folder of the real takes")
    ap.add_argument("--quick", action="store_true", help="three takes, fewer frames, small grid")
    ap.add_argument("--json", metavar="OUT", help="write the results as JSON (atomically)")
    ap.add_argument(
        "--markdown",
        metavar="OUT",
        help="write the validation page (e.g. docs/validation.md), atomically",
    )
    ap.add_argument(
        "--max-frames",
        type=int,
        default=None,
        help=f"frames per take and arm (default {MAX_FRAMES}, quick 150)",
    )
    ap.add_argument(
        "--gravity",
        choices=GRAVITY_MODES,
        default="recorded",
        help="up direction of the potential energy: recorded per frame or thorax",
    )
    ap.add_argument("--grid-n", type=int, default=N_GRID, help="swivel samples of the tuning grid")
    ap.add_argument(
        "--jobs",
        type=int,
        default=min(2, os.cpu_count() or 1),
        help="worker processes for the density fits",
    )
    ap.add_argument(
        "--from-json",
        metavar="IN",
        help="re-print (and re-write --markdown) from a previous --json output, no run",
    )
    args = ap.parse_args(argv)
    if args.max_frames is None:
        args.max_frames = 150 if args.quick else MAX_FRAMES
    if args.from_json:
        with open(args.from_json, encoding="utf-8") as fh:
            res = json.load(fh)
    else:
        res = run(args)
    print_report(res)
    if args.json:
        with atomic_write(args.json) as fh:
            json.dump(res, fh, indent=1, default=str, allow_nan=False)
            fh.write("\n")
    if args.markdown:
        text = markdown_page(res)
        with atomic_write(args.markdown) as fh:
            fh.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
