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


def main(args) -> int:
    """``validate_swivel.py --by-subject``: run (or re-read), print, write."""
    import json

    import swivel_report  # imports this module: late

    from romkit.io.atomic import atomic_write

    if args.max_frames is None:
        args.max_frames = MAX_FRAMES
    if args.from_json:
        with open(args.from_json, encoding="utf-8") as fh:
            res = json.load(fh)
    else:
        res = run(args)
    print(swivel_report.report(res))
    print(f"total {res['timing_s']['total']:.0f} s")
    if args.json:
        with atomic_write(args.json) as fh:
            json.dump(res, fh, indent=1, default=str, allow_nan=False)
            fh.write("\n")
    if args.markdown:
        with atomic_write(args.markdown) as fh:
            fh.write(swivel_report.markdown_page(res))
    return 0
