"""A short description of a take: what `romkit info` prints."""

from __future__ import annotations

from dataclasses import dataclass, field

from romkit.io.motion import Motion
from romkit.skeleton.arms import ArmChain, find_arm
from romkit.skeleton.calibration import calibration_from_motion
from romkit.skeleton.rigfile import load_rig

__all__ = ["TakeSummary", "format_summary", "summarize_motion", "summary_dict"]


@dataclass(frozen=True)
class TakeSummary:
    """Facts about a take, in SI units.

    Attributes
    ----------
    source : str or None
    n_joints, n_roots, n_channels, n_frames : int
    frame_rate : float
        Frames per second.
    duration : float
        Seconds.
    unit : str
        Detected or given length unit of the file.
    scale : float
        Metres per file unit.
    height : float
        Standing height of the calibration pose in metres.
    arms : dict of str to ArmChain
        Detected arm chains by side (``"left"``, ``"right"``; in a forest,
        ``"left (RootName)"`` per tree).
    arm_errors : dict of str to str
        Why a side has no arm.
    warnings : tuple of str
    """

    source: str | None
    n_joints: int
    n_roots: int
    n_channels: int
    n_frames: int
    frame_rate: float
    duration: float
    unit: str
    scale: float
    height: float
    arms: dict[str, ArmChain] = field(default_factory=dict)
    arm_errors: dict[str, str] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()
    calibration: str = "rest pose"


def summarize_motion(motion: Motion, *, rig=None, rest_frame: int | None = None) -> TakeSummary:
    """Describe a take: sizes, timing, unit, standing height, calibration and arm chains.

    Parameters
    ----------
    motion : Motion
    rig : RigMapping or path, optional
        A rig mapping file (docs/rigs.md); by default the arms are detected.
    rest_frame : int, optional
        The calibration frame (wins over the rig file's).
    """
    sk = motion.skeleton
    mapping = load_rig(rig)
    if rest_frame is None and mapping is not None:
        rest_frame = mapping.rest_frame
    cal = calibration_from_motion(motion, rest_frame)
    arms, errors = {}, {}
    roots = [int(r) for r in sk.roots]
    for root in roots:
        suffix = f" ({sk.names[root]})" if len(roots) > 1 else ""
        for side in ("left", "right"):
            roles = mapping.side(side) if mapping is not None else None
            try:
                arms[side + suffix] = find_arm(
                    sk, side, mapping=roles, root=root, calibration=cal, motion=motion
                )
            except ValueError as exc:
                if roles is not None:
                    assert mapping is not None  # roles come from the mapping
                    raise ValueError(f"{mapping.where()}: {exc}") from None
                errors[side + suffix] = str(exc)
    return TakeSummary(
        source=motion.source,
        n_joints=sk.n_joints,
        n_roots=len(sk.roots),
        n_channels=sk.n_channels,
        n_frames=motion.n_frames,
        frame_rate=motion.frame_rate,
        duration=motion.duration,
        unit=motion.unit,
        scale=motion.scale,
        height=cal.height(),
        arms=arms,
        arm_errors=errors,
        warnings=motion.warnings,
        calibration=cal.describe(),
    )


def format_summary(summary: TakeSummary, skeleton_names: tuple[str, ...]) -> str:
    """The summary as the text block `romkit info` prints."""
    s = summary
    lines = [str(s.source) if s.source else "<motion>"]
    lines.append(
        f"  joints      {s.n_joints} ({s.n_roots} root{'s' if s.n_roots != 1 else ''}), "
        f"{s.n_channels} channels"
    )
    lines.append(f"  frames      {s.n_frames} at {s.frame_rate:.6g} fps ({s.duration:.3f} s)")
    lines.append(
        f"  unit        {s.unit} (1 unit = {s.scale:.6g} m); standing height {s.height:.3f} m"
    )
    lines.append(f"  calibration {s.calibration}")
    for side in sorted(set(s.arms) | set(s.arm_errors), key=lambda k: (k.split()[1:], k)):
        if side in s.arms:
            a = s.arms[side]
            roles = [
                ("thorax", a.thorax),
                ("clavicle", a.clavicle),
                ("shoulder", a.shoulder),
                ("elbow", a.elbow),
                ("wrist", a.wrist),
                ("hand joint", a.hand_joint),
            ]
            desc = ", ".join(f"{k} {skeleton_names[v]!r}" for k, v in roles if v is not None)
            twists = ", ".join(repr(skeleton_names[t]) for t in a.twists)
            desc += f", twist joints {twists}" if twists else ", twist joints none"
        else:
            desc = "not found: " + s.arm_errors.get(side, "")
        label = side.replace(" ", " arm ", 1) if " " in side else side + " arm"
        lines.append(f"  {label:<11} {desc}")
    if s.warnings:
        for w in s.warnings:
            lines.append(f"  warning     {w}")
    else:
        lines.append("  warnings    none")
    return "\n".join(lines)


def summary_dict(summary: TakeSummary, skeleton_names: tuple[str, ...]) -> dict:
    """The summary as JSON-able data (`romkit info --json`): SI units, joint names.

    Parameters
    ----------
    summary : TakeSummary
    skeleton_names : tuple of str
        The take's joint names (``Skeleton.names``), to name the arms' joints.

    Returns
    -------
    dict
        ``"source"``, ``"joints"``, ``"roots"``, ``"channels"``, ``"frames"``,
        ``"frame_rate_hz"``, ``"duration_s"``, ``"unit"``, ``"metres_per_unit"``,
        ``"standing_height_m"``, ``"arms"`` (side -> role -> joint name),
        ``"arm_errors"`` and ``"warnings"``.
    """
    s = summary
    return {
        "source": s.source,
        "joints": s.n_joints,
        "roots": s.n_roots,
        "channels": s.n_channels,
        "frames": s.n_frames,
        "frame_rate_hz": s.frame_rate,
        "duration_s": s.duration,
        "unit": s.unit,
        "metres_per_unit": s.scale,
        "standing_height_m": s.height,
        "arms": {side: _role_names(a, skeleton_names) for side, a in s.arms.items()},
        "arm_errors": dict(s.arm_errors),
        "warnings": list(s.warnings),
    }


def _role_names(arm: ArmChain, names: tuple[str, ...]) -> dict[str, str]:
    roles = {"thorax": arm.thorax, "clavicle": arm.clavicle, "shoulder": arm.shoulder}
    roles |= {"elbow": arm.elbow, "wrist": arm.wrist, "hand_end": arm.hand_end}
    return {k: names[v] for k, v in roles.items() if v is not None}
