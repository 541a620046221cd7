"""The pictures of the `romkit plot` and `romkit grasp --render/--plot-cost` commands."""

from __future__ import annotations

import logging
import os
from pathlib import Path
from typing import Any

import numpy as np

from romkit.io.atomic import atomic_write

_log = logging.getLogger(__name__)

__all__ = [
    "grasp_pose_scene",
    "save_figure",
    "write_grasp_cost_plot",
    "write_grasp_render",
    "write_limits_plot",
    "write_rom_render",
    "write_take_render",
]


def save_figure(fig, path: str | os.PathLike, dpi: int = 110, *, overwrite: bool = True) -> Path:
    """Save a matplotlib figure as PNG, atomically (`overwrite`: may replace a file)."""
    out = Path(path)
    with atomic_write(out, "wb", overwrite=overwrite) as fh:
        fig.savefig(fh, format="png", dpi=dpi)
    return out


def write_rom_render(
    model,
    joint: str,
    path: str | os.PathLike,
    *,
    volume: bool = False,
    window_size=(900, 700),
    overwrite: bool = True,
) -> Path:
    """A ROM model's swing density on the sphere (or its swing-twist volume) as PNG."""
    from romkit.viz.render import save_png
    from romkit.viz.rom3d import plot_rom_volume, plot_swing_density

    if joint not in model.densities_:
        raise ValueError(f"--joint: expected one of {list(model.all_joints)}, got {joint!r}")
    draw: Any = plot_rom_volume if volume else plot_swing_density
    plotter = draw(model, joint, window_size=window_size)
    try:
        return save_png(plotter, path, overwrite=overwrite)
    finally:
        plotter.close()


def _find_take(path: str, model_path: str | os.PathLike | None) -> Path | None:
    """A take's file: as recorded (absolute, or relative to the current folder), else
    relative to the model file's folder or one of its parents (a model fitted in
    another folder, or the shipped model whose takes are repository-relative)."""
    p = Path(path)
    if p.exists():
        return p
    if model_path is not None and not p.is_absolute():
        here = Path(model_path).resolve().parent
        for d in (here, *here.parents):
            if (d / p).exists():
                return d / p
    return None


def _model_angles(model, takes, model_path=None) -> np.ndarray:
    """Arm angles of the takes given, else of the takes the model was fitted on."""
    from romkit.rom.dataset import merge_samples, samples_from_file

    recorded = [t["path"] for t in model.provenance.get("takes", [])]
    parts = []
    for p in list(takes) if takes else recorded:
        found = Path(p) if takes else _find_take(p, model_path)
        if found is None or not found.exists():
            _log.warning("%s: take not found, its angles are not shown", p)
            continue
        parts.append(samples_from_file(found))
    return merge_samples(parts).angles if parts else np.zeros((0, 7))


def write_limits_plot(
    model,
    path: str | os.PathLike,
    takes=None,
    *,
    model_path: str | os.PathLike | None = None,
    overwrite: bool = True,
) -> Path:
    """Per DOF: the data's histogram, learnt limits with intervals, JARM 1995 values.

    Parameters
    ----------
    model : RomModel
    path : str or path-like
        PNG to write.
    takes : sequence of path-like, optional
        Takes whose angles to show; default the model's own (its provenance), found
        as recorded or relative to `model_path`'s folder or its parents.
    model_path : str or path-like, optional
        The file `model` was loaded from.
    overwrite : bool, default True
        Whether an existing file may be replaced (`FileExistsError` if not).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from romkit.viz.plots import plot_limits

    angles = _model_angles(model, takes, model_path)
    if not len(angles):
        if takes:
            raise ValueError("no take to show: none of --takes was found")
        n = len(model.provenance.get("takes", []))
        where = f" beside {model_path} or" if model_path else ""
        raise ValueError(
            f"no take to show: give --takes (the model records {n} take(s), not found"
            f"{where} in the current folder)"
        )
    fig, _ = plot_limits(angles, model)
    try:
        return save_figure(fig, path, overwrite=overwrite)
    finally:
        plt.close(fig)


def write_take_render(
    motion,
    frame: int,
    path: str | os.PathLike,
    side: str = "right",
    *,
    rig=None,
    overwrite: bool = True,
) -> Path:
    """One frame of a take: skeleton and arm, as PNG (`rig`: a rig mapping, docs/rigs.md)."""
    from romkit.viz.pose3d import plot_pose, pose_scene_from_motion
    from romkit.viz.render import save_png

    if not -motion.n_frames <= frame < motion.n_frames:
        raise ValueError(f"--frame: expected a frame below {motion.n_frames}, got {frame}")
    plotter = plot_pose(pose_scene_from_motion(motion, frame, side, rig=rig))
    try:
        return save_png(plotter, path, overwrite=overwrite)
    finally:
        plotter.close()


def _body_lines(solution) -> np.ndarray:
    """Bones (m, 2, 3) of the solved body at the grasp: result.bvh's last frame."""
    from romkit.grasp.result_motion import grasp_motion
    from romkit.skeleton import forward_kinematics

    motion = grasp_motion(solution, n_frames=2)[1]
    pose = forward_kinematics(motion, end_sites=True)
    sk, p, es = motion.skeleton, pose.positions[0], pose.end_sites[0]
    bones = [(p[sk.parents[j]], p[j]) for j in range(sk.n_joints) if sk.parents[j] >= 0]
    bones += [(p[j], es[k]) for k, j in enumerate(sk.end_site_parents)]
    return np.array(bones, dtype=float).reshape(-1, 2, 3)


def grasp_pose_scene(solution):
    """A `PoseScene` of a solved grasp: the body, arm, hand with fingers, every object of
    the scene, swivel circle. A skeleton body is drawn as its skeleton (posed as in
    result.bvh), an anthropometric one as a torso."""
    from romkit.viz.pose3d import PoseScene, SwivelCircle

    r = solution.best
    i = r.best
    grasped = solution.scene.grasp.object
    R, wrist = r.poses.rotation[i], r.poses.position[i]
    elbow = r.search.elbow[i]
    hand = r.extra["hand"]
    seg = hand.segments(np.asarray(r.hand.finger_angles)[i])
    fingers = np.stack([seg.start @ R.T + wrist, seg.end @ R.T + wrist], axis=1)
    n = r.n_candidates
    frames = np.zeros((n, 4, 4))
    frames[:, :3, :3] = r.poses.rotation
    frames[:, :3, 3] = r.poses.position
    frames[:, 3, 3] = 1.0
    return PoseScene(
        shoulder=r.arm.shoulder, elbow=elbow, wrist=wrist,
        hand_end=wrist - r.arm.lengths[2] * R[:, 1], hand_rotation=R,
        finger_segments=fingers, finger_radius=seg.radius, object=r.extra["primitive"],
        swivel=SwivelCircle.from_arm(r.arm.shoulder, elbow, wrist),
        candidate_wrist_frames=frames, candidate_elbows=r.search.elbow,
        candidate_feasible=r.feasible, side=r.side, thorax=r.arm.thorax,
        title=f"{r.grasp_type} grasp, {r.side} arm",
        skeleton_lines=_body_lines(solution) if solution.body_motion is not None else None,
        other_objects=tuple(
            o.to_primitive() for o in solution.scene.objects if o.name != grasped
        ),
    )  # fmt: skip


def write_grasp_render(solution, path: str | os.PathLike, *, candidates: bool = False) -> Path:
    """The winning grasp posture as PNG (with `candidates`: every candidate's wrist
    frame and elbow too)."""
    from romkit.viz.pose3d import plot_pose
    from romkit.viz.render import save_png

    if not solution.success:
        raise ValueError(f"no grasp to render: {solution.best.reason}")
    plotter = plot_pose(grasp_pose_scene(solution), show_candidates=candidates)
    try:
        return save_png(plotter, path)
    finally:
        plotter.close()


def write_grasp_cost_plot(solution, path: str | os.PathLike, n_phi: int = 721) -> Path:
    """The winner's cost terms and total along the swivel circle, with the iterates."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from romkit.arm.ik import WristPose, solve_ik
    from romkit.viz.plots import plot_swivel_cost

    r = solution.best
    if not r.success:
        raise ValueError(f"no grasp to plot: {r.reason}")
    i = r.best
    cost, limits = r.extra["cost"], r.extra["limits"]
    phi = np.linspace(-np.pi, np.pi, n_phi)
    ik = solve_ik(r.arm, WristPose(r.poses.rotation[i], r.poses.position[i]), phi)
    terms = cost.terms(ik.angles)
    total = np.where(limits.contains(ik.angles) & ik.reachable, cost.total(ik.angles), np.nan)
    mine = r.search.trace_candidate == i
    tp = r.search.trace_phi[:, mine]
    tc = r.search.trace_cost[:, mine]
    k = int(np.argmin(tc[-1])) if tc.size else 0
    fig, ax = plt.subplots(figsize=(8, 4.5), constrained_layout=True)
    plot_swivel_cost(
        phi, terms, total, tp[:, k] if tp.size else None, tc[:, k] if tc.size else None, ax=ax,
        weights=dict(cost.weights), title=f"candidate {i}: cost along the swivel circle",
    )  # fmt: skip
    try:
        return save_figure(fig, path)
    finally:
        plt.close(fig)
