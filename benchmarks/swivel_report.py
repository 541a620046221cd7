"""Output of ``validate_swivel.py --by-subject``: the tables and docs/validation.md.

See `swivel_subjects` for what is measured.
"""

from __future__ import annotations

import numpy as np
import swivel_fig2
import validate_swivel as vs
from swivel_subjects import METHODS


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
