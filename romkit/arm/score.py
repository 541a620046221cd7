"""Score every frame of a take: anatomical angles, naturalness terms, limit violations."""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from romkit.arm.angles import ARM_DOF_NAMES
from romkit.arm.costs import DEFAULT_WEIGHTS, DensityModel, NaturalnessCost
from romkit.arm.joint_limits import JointLimits, jarm_1995_limits
from romkit.arm.model import arm_model_from_motion
from romkit.arm.take import arm_angles_from_motion, resolve_arm_rig
from romkit.io.atomic import atomic_write
from romkit.io.motion import Motion

__all__ = [
    "DEFAULT_WEIGHTS",
    "TakeScore",
    "format_score_summary",
    "score_motion",
    "score_summary_dict",
    "write_scores_csv",
]


@dataclass(frozen=True)
class TakeScore:
    """Per-frame scores of one arm.

    Attributes
    ----------
    side : str
    times : ndarray, shape (n_frames,)
        Seconds.
    angles : ndarray, shape (n_frames, 7)
        v0..v6, radians.
    terms : dict of str to ndarray, shape (n_frames,)
        Each naturalness term, unweighted.
    total : ndarray, shape (n_frames,)
        Weighted sum.
    outside : ndarray of bool, shape (n_frames, 7)
        Angles outside `limits`.
    limits : JointLimits
    """

    side: str
    times: np.ndarray
    angles: np.ndarray
    terms: dict[str, np.ndarray]
    total: np.ndarray
    outside: np.ndarray
    limits: JointLimits

    def share_outside(self) -> np.ndarray:
        """Fraction of frames outside the limits, per DOF, shape (7,)."""
        if not len(self.times):
            return np.zeros(7)
        return self.outside.mean(axis=0)

    def percentiles(self, q: tuple[float, ...] = (5, 50, 95)) -> dict[str, np.ndarray]:
        """Percentiles of each term and of the total."""
        cols = {**self.terms, "total": self.total}
        if not len(self.times):
            return {k: np.full(len(q), np.nan) for k in cols}
        return {k: np.percentile(v, q) for k, v in cols.items()}


def score_motion(
    motion: Motion,
    side: str,
    *,
    limits: JointLimits | None = None,
    weights: Mapping[str, float] | None = None,
    preset: str = "marler2009",
    density: DensityModel | None = None,
    mass: float = 70.0,
    sex: str = "male",
    rig=None,
) -> TakeScore:
    """Angles, cost terms and limit violations of one arm in every frame.

    Parameters
    ----------
    motion : Motion
    side : {"left", "right"}
    limits : JointLimits, optional
        Reference limits for the discomfort term and the violations; JARM 1995 by
        default.
    weights : mapping, optional
        Term weights; `DEFAULT_WEIGHTS` by default.
    preset : {"marler2009", "seed"}
        Discomfort form.
    density : DensityModel, optional
        Learnt joint densities; without one there is no density term.
    mass, sex
        For de Leva's segment masses in the potential-energy term.
    rig : ArmRig, RigMapping or path, optional
        The arm's rig or a rig mapping file (docs/rigs.md); detected by default.

    Raises
    ------
    ValueError
        If the motion has no frames (an ASF file read alone).

    Notes
    -----
    The potential energy is that of the arm with the trunk as in the rest pose
    (upright): the score is a function of the arm's posture only.
    """
    if motion.n_frames == 0:
        src = f"{motion.source}: " if motion.source else ""
        hint = " (an ASF file alone is a skeleton: give its AMC)" if src.endswith(".asf: ") else ""
        raise ValueError(f"{src}no frames to score{hint}")
    limits = jarm_1995_limits() if limits is None else limits
    rig = resolve_arm_rig(motion, side, rig)
    v = arm_angles_from_motion(motion, side, rig=rig)
    arm = arm_model_from_motion(motion.skeleton, side, mass=mass, sex=sex, rig=rig)
    w = dict(DEFAULT_WEIGHTS if weights is None else weights)
    if density is None:
        w.pop("density", None)
    cost = NaturalnessCost(arm, limits, w, preset=preset, density=density)
    terms = cost.terms(v)
    total = sum(float(w[k]) * terms[k] for k in cost.term_names)
    return TakeScore(side, motion.times, v, terms, np.asarray(total), ~limits.inside(v), limits)


def write_scores_csv(
    scores: list[TakeScore], path: str | os.PathLike, *, overwrite: bool = True
) -> None:
    """Write per-frame scores as CSV, atomically.

    Columns: ``frame, time_s, side``, the 7 angles in degrees (``v0_shoulder_flexion_deg``
    ...), each term, ``total``, and one ``outside_<dof>`` column (0 or 1) per DOF.
    """
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    term_names = list(scores[0].terms) if scores else []
    writer.writerow(
        ["frame", "time_s", "side"]
        + [f"v{i}_{n}_deg" for i, n in enumerate(ARM_DOF_NAMES)]
        + term_names
        + ["total"]
        + [f"outside_{n}" for n in ARM_DOF_NAMES]
    )
    for s in scores:
        deg = np.degrees(s.angles)
        for f in range(len(s.times)):
            writer.writerow(
                [f, f"{s.times[f]:.6f}", s.side]
                + [f"{x:.4f}" for x in deg[f]]
                + [f"{s.terms[k][f]:.6g}" for k in term_names]
                + [f"{s.total[f]:.6g}"]
                + [int(x) for x in s.outside[f]]
            )
    with atomic_write(path, "w", newline="", overwrite=overwrite) as fh:
        fh.write(buf.getvalue())


def format_score_summary(scores: list[TakeScore], source: str | None = None) -> str:
    """The short report `romkit score` prints."""
    lines = [str(source)] if source else []
    for s in scores:
        lines.append(f"  {s.side} arm, {len(s.times)} frames; limits: {s.limits.source}")
        share = s.share_outside()
        lines.append("    frames outside the reference limits:")
        for name, lo, hi, sh in zip(
            ARM_DOF_NAMES, s.limits.lower_degrees, s.limits.upper_degrees, share, strict=True
        ):
            lines.append(
                f"      {name:<28} [{lo + 0.0:7.1f}, {hi + 0.0:6.1f}] deg  {100 * sh:5.1f}%"
            )
        lines.append("    cost percentiles (5 / 50 / 95):")
        for k, p in s.percentiles().items():
            lines.append(f"      {k:<14} {p[0]:10.4g} {p[1]:10.4g} {p[2]:10.4g}")
    return "\n".join(lines)


def _limit_rows(v: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> dict[str, dict]:
    outside = (v < lower) | (v > upper)
    share = outside.mean(axis=0) if len(v) else np.zeros(len(ARM_DOF_NAMES))
    return {
        n: {
            "lower": float(np.degrees(lo)),
            "upper": float(np.degrees(hi)),
            "share_outside": float(f),
        }
        for n, lo, hi, f in zip(ARM_DOF_NAMES, lower, upper, share, strict=True)
    }


def score_summary_dict(scores: list[TakeScore], source: str | None = None, learnt=None) -> dict:
    """The summary as JSON-able data (`romkit score --json`), angles in degrees.

    Per arm: frames, the observed minimum and maximum of each angle, each angle's
    reference limits with the share of frames outside them, cost percentiles
    (5 / 50 / 95), and, with `learnt` (a `LearntLimits`, e.g. ``RomModel.limits``),
    the learnt limits (posterior medians) with the share of frames outside them.

    Parameters
    ----------
    scores : list of TakeScore
        One per arm scored (`score_motion`).
    source : str, optional
        The take's file name, stored as ``"source"``.
    learnt : LearntLimits, optional
        Learnt limits to compare each arm's angles with.

    Returns
    -------
    dict
        ``"source"``, ``"units"`` and ``"arms"``: side -> ``"frames"``,
        ``"observed_deg"``, ``"reference_limits"``, ``"cost_percentiles"`` and, with
        `learnt`, ``"learnt_limits"``.
    """
    arms = {}
    for s in scores:
        deg = np.degrees(s.angles)
        observed = {}
        for k, n in enumerate(ARM_DOF_NAMES):
            lo, hi = (float(deg[:, k].min()), float(deg[:, k].max())) if len(deg) else (None, None)
            observed[n] = {"min": lo, "max": hi}
        arm = {
            "frames": len(s.times),
            "observed_deg": observed,
            "reference_limits": {
                "source": s.limits.source,
                "dofs": _limit_rows(s.angles, s.limits.lower, s.limits.upper),
            },
            "cost_percentiles": {
                k: dict(zip(("p5", "p50", "p95"), map(float, p), strict=True))
                for k, p in s.percentiles().items()
            },
        }
        if learnt is not None:
            arm["learnt_limits"] = {
                "source": learnt.source,
                "dofs": _limit_rows(s.angles, learnt.lower, learnt.upper),
            }
        arms[s.side] = arm
    return {"source": source, "units": {"angle": "deg"}, "arms": arms}
