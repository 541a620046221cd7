"""Validation by subject: the swivel angle predicted from the wrist pose, per subject.

Run through ``python benchmarks/validate_swivel.py --by-subject [--json OUT]
[--markdown docs/validation.md]``. Two protocols on every arm-rich take of
``../shared/mocap`` (`SUBJECT_TAKES`, screened as `validate_swivel.screen` does):

(a) leave one subject out: train on every other subject's takes, test on the subject's;
(b) same subject, other takes: for a subject with several arm-rich takes, train on the
    subject's other takes only, test on the held-out take.

Methods, all in the same run on the same frames: ``const`` the training frames'
circular median ``phi``; ``disp`` displacement only; ``fact`` romkit's default cost with
the factorised density (`romkit.arm.score.DEFAULT_WEIGHTS`, marler2009, a `RomModel`
fitted on the training frames); ``joint`` the same cost without the factorised density
plus ``w * (-log p(phi | wrist pose))`` of `romkit.rom.conditional.SwivelDensity` fitted on
the training frames, ``w`` tuned inside the training folds (inner folds: leave one
training subject out for (a), one training take out for (b)). ``joint`` is searched
within three feasibility boxes: JARM 1995, the learnt box of the training angles, the
physical domain. Each frame's swivel angle is the least cost on a grid of `N_PHI`
swivel samples (vectorised over frames and samples) inside the box; a frame with no
sample inside it is searched in the physical domain (as `validate_swivel` does).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import swivel_fig2
import validate_swivel as vs

from romkit.arm import NaturalnessCost
from romkit.arm.costs import density_cost
from romkit.arm.ik import solve_ik, swivel_angle_from_positions
from romkit.arm.joint_limits import jarm_1995_limits
from romkit.arm.score import DEFAULT_WEIGHTS
from romkit.arm.swivel_cost import pose_features
from romkit.posture.swivel_predict import RecordedSwivel, arms_by_gravity, physical_limits
from romkit.rom import RomModel, SwingTwistDensity
from romkit.rom.conditional import SwivelDensity, data_limits
from romkit.rom.features import ARM_JOINTS, DISTAL_AXIS, arm_joint_quaternions_from_angles
from romkit.rom.fitting import FIT_GRID

#: (take, subject) of every candidate; the same motion in another format or rig
#: (``cmu/01_01.amc``, ``iclone/001_01.bvh``) is not listed.
SUBJECT_TAKES = (
    ("cmu/01_01.bvh", "cmu01"),
    *((f"cmu/subject01/01_0{i}.amc", "cmu01") for i in range(2, 7)),
    *((f"cmu/subject03/03_0{i}.amc", "cmu03") for i in range(1, 5)),
    ("cmu/11_01.amc", "cmu11"),
    ("cmu/12_01_walk.bvh", "cmu12"),
    ("optitrack/louise.bvh", "louise"),
    ("optitrack/walk.bvh", "optitrack-walk"),
    ("optitrack/milad.bvh", "milad"),
    ("mixamo/mocapbank.bvh", "mocapbank"),
    ("mixamo/freebvh_mixamo.bvh", "freebvh"),
)
#: Frames per take and arm (every `validate_swivel.STRIDE`-th off-axis frame at least).
MAX_FRAMES = 150
N_PHI = 360  # swivel samples per turn (1 deg)
#: Candidate weights of the joint density term (displacement 1).
W_GRID = (0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0)
NLL_FLOOR = 1e-3  # density floor of the -log p term (per radian)
BASE_WEIGHTS = {k: v for k, v in DEFAULT_WEIGHTS.items() if k != "density"}
LIMIT_MODES = ("jarm", "learnt", "physical")
METHODS = (
    ("const", "constant phi (training circular median)"),
    ("disp", "displacement only, JARM box"),
    ("fact", "romkit default cost, factorised density, JARM box"),
    ("joint-jarm", "default terms + pose-conditioned density, JARM box"),
    ("joint-learnt", "default terms + pose-conditioned density, learnt box"),
    ("joint-physical", "default terms + pose-conditioned density, physical box"),
    ("joint-w3", "as joint-jarm with the default density weight 3 (grasp default)"),
    ("hand-axis", "leak check: elbow on the hand's long axis (no training)"),
)


@dataclass
class Arm:
    """One arm of a take on the swivel grid."""

    take: str
    side: str
    subject: str
    rec: RecordedSwivel
    X: np.ndarray  # (m, 12) pose features
    base: np.ndarray  # (m, k) displacement + potential + discomfort, default weights
    disp: np.ndarray  # (m, k)
    angles: np.ndarray  # (m, k, 7) float32
    jarm: np.ndarray  # (m, k) bool, relaxed to all-True where no sample is inside
    physical: np.ndarray  # (m, k) bool

    @property
    def key(self) -> str:
        return f"{self.take}|{self.side}"


def features_of(rec: RecordedSwivel) -> np.ndarray:
    """`pose_features` of a recorded arm's wrist poses."""
    arm = rec.arm
    return pose_features(
        arm.points_to_side(rec.pose.position), arm.rotations_to_side(rec.pose.rotation), arm.reach
    )


def grid_arm(take: str, side: str, subject: str, rec: RecordedSwivel, gravity: str) -> Arm:
    phi = -np.pi + (2 * np.pi / N_PHI) * np.arange(N_PHI)
    lim = jarm_1995_limits()
    m = rec.phi.size
    base = np.zeros((m, N_PHI))
    disp = np.zeros((m, N_PHI))
    angles = np.zeros((m, N_PHI, 7), np.float32)
    for idx, arm in arms_by_gravity(rec, gravity):
        pose = type(rec.pose)(rec.pose.rotation[idx, None], rec.pose.position[idx, None])
        v = solve_ik(arm, pose, phi).angles
        t = NaturalnessCost(arm, lim, BASE_WEIGHTS).terms(v)
        base[idx] = sum(BASE_WEIGHTS[k] * t[k] for k in BASE_WEIGHTS)
        disp[idx] = t["displacement"]
        angles[idx] = v
    jarm = lim.contains(angles)
    jarm[~jarm.any(1)] = True
    physical = physical_limits().contains(angles)
    physical[~physical.any(1)] = True
    return Arm(take, side, subject, rec, features_of(rec), base, disp, angles, jarm, physical)


def _argmin_phi(total: np.ndarray, mask: np.ndarray) -> np.ndarray:
    phi = -np.pi + (2 * np.pi / N_PHI) * np.arange(N_PHI)
    return phi[np.argmin(np.where(mask, total, np.inf), axis=1)]


def nll_grid(density: SwivelDensity, arm: Arm) -> np.ndarray:
    phi = -np.pi + (2 * np.pi / N_PHI) * np.arange(N_PHI)
    lp = density.log_pdf_grid(arm.X, phi)
    return -np.logaddexp(lp, math.log(NLL_FLOOR))


def fit_factorised(train: list[Arm]) -> RomModel:
    """`RomModel` (no limits) from the training frames' recorded angles."""
    v = np.concatenate([a.rec.angles for a in train])
    q = arm_joint_quaternions_from_angles(v)
    stats = {
        j: SwingTwistDensity(axis=DISTAL_AXIS, grid=FIT_GRID, keep_samples=False).accumulate(q[j])
        for j in ARM_JOINTS
    }
    return RomModel.fit(stats, None, grid=FIT_GRID)


def fit_joint(train: list[Arm], groups: list[str], **params) -> SwivelDensity:
    X = np.concatenate([a.X for a in train])
    y = np.concatenate([a.rec.phi for a in train])
    g = np.concatenate([np.full(a.X.shape[0], grp) for a, grp in zip(train, groups, strict=True)])
    return SwivelDensity(**params).fit(X, y, groups=g)


def learnt_mask(limits, arm: Arm) -> np.ndarray:
    m = limits.contains(arm.angles)
    m[~m.any(1)] = True
    return m


def tune_w(inner: list[tuple[list[Arm], SwivelDensity]], masks) -> float:
    """The weight of least mean per-arm median error over the inner folds."""
    best, best_w = np.inf, W_GRID[0]
    cache = [[(a, nll_grid(d, a)) for a in test] for test, d in inner]
    for w in W_GRID:
        meds = []
        for fold in cache:
            for a, nll in fold:
                p = _argmin_phi(a.base + w * nll, masks(a))
                meds.append(np.median(vs.swivel_error_degrees(p, a.rec.phi)))
        s = float(np.mean(meds)) if meds else np.inf
        if s < best:
            best, best_w = s, w
    return best_w


def evaluate_fold(
    train: list[Arm], test: list[Arm], inner_groups: list[str], label: str, fig2: bool = False
) -> dict:
    """Every method on `test`, trained on `train` (inner folds by `inner_groups`)."""
    t0 = time.perf_counter()
    train_phi = np.concatenate([a.rec.phi for a in train])
    phi_c = vs.circular_median(train_phi)
    fact = fit_factorised(train)
    dens = fit_joint(train, inner_groups)
    fixed = {
        "bandwidth": dens.bandwidth_,
        "rotation_concentration": dens.rotation_concentration_,
        "kappa": dens.kappa_,
    }
    box = data_limits(np.concatenate([a.rec.angles for a in train]))
    # inner folds: the weight of the density term, on training data only
    inner = []
    for g in sorted(set(inner_groups)):
        tr = [a for a, gg in zip(train, inner_groups, strict=True) if gg != g]
        te = [a for a, gg in zip(train, inner_groups, strict=True) if gg == g]
        if tr and te:
            inner.append((te, fit_joint(tr, [gg for gg in inner_groups if gg != g], **fixed)))
    ws = {
        "jarm": tune_w(inner, lambda a: a.jarm),
        "learnt": tune_w(inner, lambda a: learnt_mask(box, a)),
        "physical": tune_w(inner, lambda a: a.physical),
    }
    out = {}
    for a in test:
        nll = nll_grid(dens, a)
        fd = density_cost(a.angles.astype(float), fact)
        pred = {
            "const": np.full(a.rec.phi.shape, phi_c),
            "disp": _argmin_phi(a.disp, a.jarm),
            "fact": _argmin_phi(a.base + DEFAULT_WEIGHTS["density"] * fd, a.jarm),
            "joint-jarm": _argmin_phi(a.base + ws["jarm"] * nll, a.jarm),
            "joint-learnt": _argmin_phi(a.base + ws["learnt"] * nll, learnt_mask(box, a)),
            "joint-physical": _argmin_phi(a.base + ws["physical"] * nll, a.physical),
            "joint-w3": _argmin_phi(a.base + DEFAULT_WEIGHTS["density"] * nll, a.jarm),
        }
        pred["hand-axis"] = hand_axis_phi(a.rec)
        out[a.key] = {k: vs.swivel_error_degrees(p, a.rec.phi) for k, p in pred.items()}
        out[a.key]["_inside_jarm"] = vs_inside(a, jarm_1995_limits())
        out[a.key]["_inside_learnt"] = vs_inside(a, box)
    counts = None
    if fig2:  # Fig. 2 with the adopted cost (JARM box, the fold's weight)
        rng = np.random.default_rng(0)
        weights = {**BASE_WEIGHTS, "density": ws["jarm"]}
        parts = [swivel_fig2.measure(a.rec, dens, weights, rng) for a in test]
        counts = {k: int(sum(p[k] for p in parts)) for k in parts[0]}
    info = {
        "fold": label,
        "fig2": counts,
        "train_frames": int(train_phi.size),
        "bandwidth": fixed,
        "weights": ws,
        "seconds": time.perf_counter() - t0,
    }
    return {"errors": out, "info": info}


def vs_inside(a: Arm, limits) -> np.ndarray:
    """Whether each recorded posture is inside `limits`."""
    return limits.contains(a.rec.angles)


def hand_axis_phi(rec: RecordedSwivel) -> np.ndarray:
    """Swivel angle of the elbow ``wrist + L2 * y_hand`` (the forearm along the hand)."""
    elbow = rec.pose.position + rec.arm.lengths[1] * rec.pose.rotation[:, :, 1]
    return swivel_angle_from_positions(rec.arm, elbow, rec.pose.position)


def leak_check(arms: list[Arm]) -> dict:
    """Does the recorded wrist pose alone give the recorded swivel angle away?

    The hand's long axis (-Y of the hand frame) put at the wrist gives an elbow
    ``wrist + L2 * y_hand``, i.e. the forearm taken along the hand: exact only if the
    wrist never bends (then the hand rotation would carry the answer). The median
    error of that elbow's ``phi`` and the wrist angles' spread are reported.
    """
    out = {}
    for a in arms:
        rec = a.rec
        e = vs.swivel_error_degrees(hand_axis_phi(rec), rec.phi)
        v5, v6 = np.degrees(rec.angles[:, 5]), np.degrees(rec.angles[:, 6])
        out[a.key] = {
            "hand_axis_median_deg": float(np.median(e)),
            "wrist_flexion_p5_p95": [float(x) for x in np.percentile(v5, [5, 95])],
            "wrist_deviation_p5_p95": [float(x) for x in np.percentile(v6, [5, 95])],
        }
    return out


def stats(e: np.ndarray) -> dict:
    return {
        "n": int(e.size),
        "median_deg": float(np.median(e)),
        "p90_deg": float(np.percentile(e, 90)),
        "rms_deg": float(np.sqrt(np.mean(e * e))),
    }


def summarise(folds: list[dict]) -> dict:
    per, pooled = {}, {k: [] for k, _ in METHODS}
    inside = {"jarm": [], "learnt": []}
    for f in folds:
        for key, errs in f["errors"].items():
            per[key] = {k: stats(errs[k]) for k, _ in METHODS}
            for k, _ in METHODS:
                pooled[k].append(errs[k])
            inside["jarm"].append(errs["_inside_jarm"])
            inside["learnt"].append(errs["_inside_learnt"])
    summ = {k: stats(np.concatenate(v)) for k, v in pooled.items() if v}
    fig = [f["info"]["fig2"] for f in folds if f["info"].get("fig2")]
    fig2 = {k: int(sum(c[k] for c in fig)) for k in fig[0]} if fig else None
    share = {k: float(np.mean(np.concatenate(v))) for k, v in inside.items() if v}
    return {"per_arm": per, "pooled": summ, "recorded_inside": share, "fig2": fig2}


def run(args) -> dict:
    t_start = time.perf_counter()
    mocap = Path(args.mocap)
    subject_of = dict(SUBJECT_TAKES)
    rels = tuple(t for t, _ in SUBJECT_TAKES if (mocap / t).exists())
    screening = vs.screen(mocap, rels)
    arms: list[Arm] = []
    frames = {}
    for r in screening:
        for side in vs.SIDES:
            if not r["arms"].get(side, {}).get("arm_rich"):
                continue
            rec, info = vs.load_arm(mocap, r["take"], side, args.max_frames)
            arms.append(grid_arm(r["take"], side, subject_of[r["take"]], rec, args.gravity))
            frames[arms[-1].key] = info
    t_load = time.perf_counter() - t_start
    subjects = sorted({a.subject for a in arms})
    print(f"{len(arms)} arms of {len(subjects)} subjects loaded in {t_load:.0f} s")
    # (a) leave one subject out
    loso = []
    for s in subjects:
        train = [a for a in arms if a.subject != s]
        test = [a for a in arms if a.subject == s]
        f = evaluate_fold(train, test, [a.subject for a in train], f"subject {s}", fig2=True)
        print(f"  (a) {s}: w={f['info']['weights']} ({f['info']['seconds']:.0f} s)")
        loso.append(f)
    # (b) same subject, other takes
    same = []
    for s in subjects:
        takes = sorted({a.take for a in arms if a.subject == s})
        if len(takes) < 2:
            continue
        for t in takes:
            train = [a for a in arms if a.subject == s and a.take != t]
            test = [a for a in arms if a.take == t]
            f = evaluate_fold(train, test, [a.take for a in train], f"{s} take {t}")
            print(f"  (b) {t}: w={f['info']['weights']} ({f['info']['seconds']:.0f} s)")
            same.append(f)
    return {
        "benchmark": "validate_swivel --by-subject",
        "gravity": args.gravity,
        "max_frames": args.max_frames,
        "stride": vs.STRIDE,
        "n_phi": N_PHI,
        "w_grid": list(W_GRID),
        "subjects": {a.key: a.subject for a in arms},
        "screening": screening,
        "frames": frames,
        "methods": [{"key": k, "label": lab} for k, lab in METHODS],
        "leak_check": leak_check(arms),
        "loso": {**summarise(loso), "folds": [f["info"] for f in loso]},
        "same_subject": {**summarise(same), "folds": [f["info"] for f in same]},
        "timing_s": {"load": t_load, "total": time.perf_counter() - t_start},
    }


# --------------------------------------------------------------------------- output
def _pooled_table(part: dict) -> list[str]:
    lines = ["| method | frames | median deg | p90 deg | RMS deg |", "|---|---:|---:|---:|---:|"]
    for k, lab in METHODS:
        s = part["pooled"][k]
        lines.append(
            f"| `{k}`: {lab} | {s['n']} | {s['median_deg']:.1f} | {s['p90_deg']:.1f} | "
            f"{s['rms_deg']:.1f} |"
        )
    return lines


def _per_arm_table(part: dict, subjects: dict) -> list[str]:
    keys = [k for k, _ in METHODS]
    lines = [
        "| take / arm (subject, frames) | " + " | ".join(f"`{k}`" for k in keys) + " |",
        "|---|" + "---:|" * len(keys),
    ]
    for arm, r in part["per_arm"].items():
        t, s = arm.split("|")
        cells = [f"{r[k]['median_deg']:.1f} / {r[k]['p90_deg']:.1f}" for k in keys]
        n = r[keys[0]]["n"]
        lines.append(f"| {t} {s} ({subjects[arm]}, {n}) | " + " | ".join(cells) + " |")
    return lines


def _folds(part: dict) -> list[str]:
    out = []
    for f in part["folds"]:
        b, w = f["bandwidth"], f["weights"]
        out.append(
            f"- {f['fold']}: {f['train_frames']} training frames; bandwidths h "
            f"{b['bandwidth']:g}, k {b['rotation_concentration']:g}, kappa {b['kappa']:g}; "
            f"density weight (jarm / learnt / physical) {w['jarm']:g} / {w['learnt']:g} / "
            f"{w['physical']:g}"
        )
    return out


def verdict(res: dict) -> dict:
    """Targets of issue 13 and whether the joint density wins on both protocols."""
    a, b = res["loso"]["pooled"], res["same_subject"]["pooled"]
    best = {}
    for name, part in (("loso", a), ("same_subject", b)):
        joint = min(
            (k for k, _ in METHODS if k.startswith("joint-")), key=lambda k: part[k]["median_deg"]
        )
        best[name] = joint
    jarm_wins = all(
        part["joint-jarm"]["median_deg"] < part["fact"]["median_deg"] for part in (a, b)
    )
    return {
        "target_same_subject_5deg": b["joint-jarm"]["median_deg"] <= 5.0,
        "target_loso_10deg": a["joint-jarm"]["median_deg"] <= 10.0,
        "target_2x_const": all(
            part["joint-jarm"]["median_deg"] * 2 <= part["const"]["median_deg"] for part in (a, b)
        ),
        "joint_beats_factorised_both": jarm_wins,
        "learnt_beats_jarm_both": all(
            part["joint-learnt"]["median_deg"] < part["joint-jarm"]["median_deg"] for part in (a, b)
        ),
        "best_joint_variant": best,
    }


def report(res: dict, md: bool = True) -> str:
    """The by-subject results as markdown (the top of docs/validation.md)."""
    v = verdict(res)
    lines = []
    for title, key in (
        ("(a) Leave one subject out", "loso"),
        ("(b) Same subject, other takes", "same_subject"),
    ):
        part = res[key]
        lines += [f"### {title}", "", "Pooled over all held-out frames:", ""]
        lines += _pooled_table(part)
        ins = part["recorded_inside"]
        lines += [
            "",
            f"Recorded postures inside the JARM box: {100 * ins['jarm']:.0f} %; inside the "
            f"learnt box of the training frames: {100 * ins['learnt']:.0f} %.",
            "",
            "Per take and arm, median / p90 (deg):",
            "",
        ]
        lines += _per_arm_table(part, res["subjects"])
        lines += ["", "Folds (everything chosen on the training frames only):", ""]
        lines += _folds(part)
        lines.append("")
    fig = res["loso"].get("fig2")
    if fig:
        n = fig["frames"]
        lines += [
            "### Fig. 2 with the adopted cost",
            "",
            f"On {n} held-out frames of (a) with a feasible swivel angle inside JARM "
            f"(up to {swivel_fig2.FRAMES_PER_ARM} per arm, the fold's density and weight, "
            f"the trunk upright), the cost sampled every {swivel_fig2.STEP_DEG:g} deg is "
            f"unimodal on the feasible arc(s) in {100 * fig['unimodal'] / n:.1f} %; plain "
            f"golden section on the longest arc reaches the dense sweep's minimum in "
            f"{100 * fig['golden'] / n:.1f} %, the robust search in "
            f"{100 * fig['robust'] / n:.1f} % (within a relative 1e-6).",
            "",
        ]
    lines += ["### Leak check", ""]
    lc = res["leak_check"]
    med = np.median([r["hand_axis_median_deg"] for r in lc.values()])
    lo_arm = min(lc, key=lambda k: lc[k]["hand_axis_median_deg"])
    lo = lc[lo_arm]["hand_axis_median_deg"]
    dev = np.median(
        [r["wrist_deviation_p5_p95"][1] - r["wrist_deviation_p5_p95"][0] for r in lc.values()]
    )
    fl = np.median(
        [r["wrist_flexion_p5_p95"][1] - r["wrist_flexion_p5_p95"][0] for r in lc.values()]
    )
    lines += [
        "The wrist pose given to the predictors is the hand rotation and the wrist position. "
        "If the rig built the hand's frame from the forearm (a wrist that never bends), the "
        "hand's long axis put at the wrist would give the recorded elbow back. It does not: "
        f"the elbow `wrist + L2 * y_hand` has a median swivel error of {med:.1f} deg over "
        f"the arms (lowest: {lo_arm.replace('|', ' ')}, {lo:.1f} deg: where the wrist "
        "barely bends, as in walking, the hand's axis does carry the forearm's direction, "
        "which is why `hand-axis` is in the tables), and the recorded wrist angles move (median "
        f"p5-p95 span over the arms: flexion {fl:.0f} deg, deviation {dev:.0f} deg). The "
        "training frames never include the held-out take (b) or subject (a); the same motion "
        "in another format or rig (`cmu/01_01.amc`, `iclone/001_01.bvh`) is not used.",
        "",
        "### Verdict",
        "",
    ]
    a, b = res["loso"]["pooled"], res["same_subject"]["pooled"]
    lines += [
        f"- Same subject, other takes (`joint-jarm`): median {b['joint-jarm']['median_deg']:.1f} "
        f"deg (target <= 5: {'met' if v['target_same_subject_5deg'] else 'not met'}); "
        f"constant {b['const']['median_deg']:.1f}, factorised {b['fact']['median_deg']:.1f}.",
        f"- Leave one subject out (`joint-jarm`): median {a['joint-jarm']['median_deg']:.1f} deg "
        f"(target <= 10: {'met' if v['target_loso_10deg'] else 'not met'}); constant "
        f"{a['const']['median_deg']:.1f}, factorised {a['fact']['median_deg']:.1f}.",
        f"- At least 2x better than the constant on both: "
        f"{'yes' if v['target_2x_const'] else 'no'}.",
        f"- Pose-conditioned density beats the factorised one on both (a) and (b): "
        f"{'yes' if v['joint_beats_factorised_both'] else 'no'} (medians "
        f"{a['joint-jarm']['median_deg']:.2f} vs {a['fact']['median_deg']:.2f} and "
        f"{b['joint-jarm']['median_deg']:.2f} vs {b['fact']['median_deg']:.2f} deg).",
        f"- The learnt box beats the JARM box (both with the joint density) on both: "
        f"{'yes' if v['learnt_beats_jarm_both'] else 'no'} (medians "
        f"{a['joint-learnt']['median_deg']:.2f} vs {a['joint-jarm']['median_deg']:.2f} and "
        f"{b['joint-learnt']['median_deg']:.2f} vs {b['joint-jarm']['median_deg']:.2f} deg; "
        f"p90 {a['joint-learnt']['p90_deg']:.1f} vs {a['joint-jarm']['p90_deg']:.1f} and "
        f"{b['joint-learnt']['p90_deg']:.1f} vs {b['joint-jarm']['p90_deg']:.1f} deg). "
        "A median difference under about 0.5 deg is within the 1 deg swivel sampling.",
        "",
        "Takes used (arm-rich arms): "
        + ", ".join(
            f"`{t}` ({sub})"
            for t, sub in dict((k.split("|")[0], sub) for k, sub in res["subjects"].items()).items()
        )
        + ".",
        "",
    ]
    return "\n".join(lines)


def main(args) -> int:
    """``validate_swivel.py --by-subject``: run (or re-read), print, write."""
    import json

    from romkit.io.atomic import atomic_write

    if args.max_frames is None:
        args.max_frames = MAX_FRAMES
    if args.from_json:
        with open(args.from_json, encoding="utf-8") as fh:
            res = json.load(fh)
    else:
        res = run(args)
    print(report(res))
    print(f"total {res['timing_s']['total']:.0f} s")
    if args.json:
        with atomic_write(args.json) as fh:
            json.dump(res, fh, indent=1, default=str, allow_nan=False)
            fh.write("\n")
    if args.markdown:
        with atomic_write(args.markdown) as fh:
            fh.write(markdown_page(res))
    return 0


PAGE = """# Validation against real motion

*This page is written by `benchmarks/validate_swivel.py --by-subject --markdown
docs/validation.md` ({total:.0f} s on {cpus} CPUs shared with other jobs); edit the script,
not the page. The older leave-one-*take*-out validation of the cost weights is in
[validation_takes.md](validation_takes.md).*

## What is measured

The swivel angle `phi` is the one degree of freedom the wrist pose leaves to the arm
(`romkit.arm.ik`). For every kept frame of real takes, the recorded wrist pose (hand
rotation and wrist position in the arm model's frame, the trunk's motion removed) is
given to each predictor, and its `phi` is compared with the recorded one (absolute
wrapped error, deg).

- **Subjects.** Every take of `../shared/mocap` with an arm-rich arm (elbow flexion
  p5-p95 span >= {min_flex:g} deg over >= {min_frames} frames), grouped by subject: CMU
  subject 1 (`cmu/01_01.bvh`, `cmu/subject01/01_02..06.amc`), CMU subject 3
  (`cmu/subject03/`), CMU 11, CMU 12, and one subject per other source take (louise,
  OptiTrack walk, milad, mocapbank, free Mixamo). The same motion in another format or
  rig (`cmu/01_01.amc`, `iclone/001_01.bvh`) is not used.
- **(a) Leave one subject out:** train on all other subjects, test on the subject.
  **(b) Same subject, other takes:** for subjects with several arm-rich takes, train on
  the subject's other takes only, test on the held-out take.
- **Frames.** CMU's inserted T-pose is dropped; frames whose recorded elbow is within
  5 cm of the shoulder-wrist axis are left out; the rest are taken every {stride}th
  (more sparsely where needed) up to {max_frames} per take and arm. The same frames are
  the training frames of the other folds.
- **Search.** Every method's `phi` is the least cost on {n_phi} swivel samples (1 deg;
  vectorised over frames and samples) inside its box; a frame with no sample inside the
  box is searched in the physical domain of the angles. The default terms are
  `romkit.arm.score.DEFAULT_WEIGHTS` (displacement 1, potential 0.01 with each frame's
  recorded up direction, discomfort 1, marler2009).
- **Methods.** `const`: the training frames' circular median `phi`. `disp`:
  displacement only. `fact`: romkit's default cost with the factorised density (a
  `RomModel` fitted on the training frames, eq. 5 with weight 3). `joint-*`: the
  default terms without the factorised density plus `w * (-log(p(phi | pose) +
  1e-3))` of `romkit.rom.conditional.SwivelDensity` fitted on the training frames, in
  the JARM box, the learnt box of the training angles
  (`romkit.rom.conditional.data_limits`: their 0.5-99.5 % range widened by 5 deg), or
  the physical domain. `hand-axis` is the leak check below, not a predictor.
- **Tuning on training data only.** The density's three bandwidths maximise the
  held-out log-likelihood of `phi` given the pose, the folds being the training
  subjects (a) or takes (b). The weight `w` (from {w_grid}) minimises the mean per-arm
  median error over inner folds (one training subject (a) or take (b) out, densities
  refitted without it, bandwidths kept). Nothing is chosen on the held-out frames.

## Results

{report}
## What the numbers do not show

- **Few subjects.** Six subjects with arm-rich takes, two of them (CMU 1 and 3) with
  several takes; protocol (b) rests on those two. CMU 3's takes are walks; CMU 1's
  are playground climbing and swinging.
- **Joint centres are the exporters'.** The recorded `phi` inherits the rigs'
  joint-centre and rest-pose errors.
- **Frame by frame.** Each frame is predicted from its own wrist pose alone.
- **The grid search.** 1 deg swivel samples; the grasp solver's robust search finds the
  same minima (Fig. 2 above), so its errors differ from these by the sampling only.
"""


def markdown_page(res: dict) -> str:
    """The whole docs/validation.md page."""
    import os

    return PAGE.format(
        total=res["timing_s"]["total"],
        cpus=os.cpu_count(),
        min_flex=vs.MIN_FLEXION_RANGE,
        min_frames=vs.MIN_FRAMES,
        stride=res["stride"],
        max_frames=res["max_frames"],
        n_phi=res["n_phi"],
        w_grid=", ".join(f"{w:g}" for w in res["w_grid"]),
        report=report(res),
    )
