"""An arm posture in 3-D: torso, arm tubes, hand and fingers, object, swivel circle.

`PoseScene` is the plain input (world coordinates, metres, ``Y`` up), filled by the grasp
pipeline (`romkit grasp --render`) or from a take (`pose_scene_from_motion`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pyvista as pv

from romkit.viz.render import DEFAULT_WINDOW, new_plotter

__all__ = ["PoseScene", "SwivelCircle", "plot_pose", "pose_scene_from_motion", "primitive_mesh"]

ARM_COLOUR = "#e0ac69"
JOINT_COLOUR = "#8c5a2b"
OBJECT_COLOUR = "#e41a1c"
OTHER_OBJECT_COLOUR = "#a6a6a6"
SWIVEL_COLOUR = "#377eb8"
ELBOW_COLOUR = "#ffd92f"


@dataclass(frozen=True)
class SwivelCircle:
    """The circle the elbow can lie on: `center` (3,), unit `normal` (3,), `radius` (m)."""

    center: np.ndarray
    normal: np.ndarray
    radius: float

    @classmethod
    def from_arm(cls, shoulder, elbow, wrist) -> SwivelCircle:
        """The circle about the shoulder-wrist axis through `elbow` (each (3,))."""
        s, e, w = (np.asarray(a, dtype=float) for a in (shoulder, elbow, wrist))
        n = (w - s) / np.linalg.norm(w - s)
        c = s + ((e - s) @ n) * n
        return cls(c, n, float(np.linalg.norm(e - c)))

    def points(self, n: int = 181) -> np.ndarray:
        """`n` points around the circle (closed: last = first), shape (n, 3)."""
        nrm = np.asarray(self.normal, dtype=float)
        a = np.array([1.0, 0.0, 0.0]) if abs(nrm[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        u = np.cross(nrm, a)
        u /= np.linalg.norm(u)
        v = np.cross(nrm, u)
        t = np.linspace(0.0, 2.0 * np.pi, n)[:, None]
        return np.asarray(self.center) + self.radius * (np.cos(t) * u + np.sin(t) * v)


@dataclass
class PoseScene:
    """Everything `plot_pose` draws, world coordinates (metres).

    Attributes
    ----------
    shoulder, elbow, wrist, hand_end : ndarray, shape (3,)
        Joint centres; `hand_end` ends the hand segment (knuckles or fingertips).
    hand_rotation : ndarray, shape (3, 3), optional
        Hand frame (columns; the anatomical frame: column 1 proximal, column 0 the
        palm normal axis, column 2 radial). Orients the palm plate.
    finger_segments : ndarray, shape (n, 2, 3), optional
        Finger segment endpoints (e.g. ``HandModel.segments`` start/end, in world).
    finger_radius : float or ndarray, shape (n,), optional
        Tube radii (m) of the finger segments (default a fixed share of the arm).
    object : Primitive, optional
        A `romkit.grasp.primitives` shape.
    swivel : SwivelCircle, optional
        The elbow circle; the chosen `elbow` is marked on it.
    candidate_wrist_frames : ndarray, shape (n, 4, 4), optional
        Homogeneous wrist poses of candidates, drawn as small RGB triads.
    candidate_elbows : ndarray, shape (n, 3), optional
    candidate_feasible : ndarray of bool, shape (n,), optional
        Infeasible candidates are drawn grey.
    skeleton_lines : ndarray, shape (m, 2, 3), optional
        Bones of a whole skeleton, drawn thin (replaces the torso stub).
    other_objects : sequence of Primitive
        The scene's other objects (a table, ...), drawn grey.
    side : {"left", "right"}
    thorax : ndarray, shape (3, 3)
        Thorax frame (columns: subject's left, up, forward), for the torso stub.
    title : str
    """

    shoulder: np.ndarray
    elbow: np.ndarray
    wrist: np.ndarray
    hand_end: np.ndarray
    hand_rotation: np.ndarray | None = None
    finger_segments: np.ndarray | None = None
    finger_radius: float | np.ndarray | None = None
    object: object | None = None
    swivel: SwivelCircle | None = None
    candidate_wrist_frames: np.ndarray | None = None
    candidate_elbows: np.ndarray | None = None
    candidate_feasible: np.ndarray | None = None
    skeleton_lines: np.ndarray | None = None
    other_objects: tuple = ()
    side: str = "right"
    thorax: np.ndarray | None = None
    title: str = ""

    def __post_init__(self) -> None:
        for k in ("shoulder", "elbow", "wrist", "hand_end"):
            v = np.asarray(getattr(self, k), dtype=float)
            if v.shape != (3,):
                raise ValueError(f"Expected `{k}` to have shape (3,), got {v.shape}")
            setattr(self, k, v)
        if self.side not in ("left", "right"):
            raise ValueError(f"Expected `side` to be 'left' or 'right', got {self.side!r}")

    @property
    def scale(self) -> float:
        """Upper-arm length, sizing tubes and markers."""
        return float(np.linalg.norm(self.elbow - self.shoulder)) or 0.3


def _tube(a, b, radius: float) -> pv.PolyData:
    a, b = np.asarray(a, float), np.asarray(b, float)
    h = float(np.linalg.norm(b - a))
    if h < 1e-12:
        return pv.Sphere(radius=radius, center=a)
    return pv.Capsule(
        center=(a + b) / 2, direction=(b - a) / h, radius=radius, cylinder_length=h, resolution=24
    )


def primitive_mesh(shape) -> pv.PolyData:
    """A pyvista surface of a `romkit.grasp.primitives` shape."""
    kind = getattr(shape, "kind", None)
    if kind == "sphere":
        return pv.Sphere(
            radius=shape.radius, center=shape.center, theta_resolution=48, phi_resolution=48
        )
    if kind == "cylinder":
        return pv.Cylinder(
            center=shape.center,
            direction=shape.axis,
            radius=shape.radius,
            height=shape.height,
            resolution=64,
            capping=True,
        ).triangulate()
    if kind == "capsule":
        return pv.Capsule(
            center=shape.center,
            direction=shape.axis,
            radius=shape.radius,
            cylinder_length=shape.length,
            resolution=48,
        )
    if kind == "box":
        h = np.asarray(shape.half_extents)
        box = pv.Cube(x_length=2 * h[0], y_length=2 * h[1], z_length=2 * h[2])
        m = np.eye(4)
        m[:3, :3] = np.asarray(shape.rotation)
        m[:3, 3] = np.asarray(shape.center)
        return box.transform(m, inplace=False)
    raise TypeError(f"Expected a romkit.grasp.primitives shape, got {type(shape).__name__}")


def _torso(scene: PoseScene, s: float) -> pv.PolyData:
    t = np.eye(3) if scene.thorax is None else np.asarray(scene.thorax, dtype=float)
    lateral = t[:, 0] * (1.0 if scene.side == "left" else -1.0)
    up = t[:, 1]
    half = np.array([0.55 * s, 0.8 * s, 0.3 * s])  # left, up, forward half-extents
    centre = scene.shoulder - lateral * (half[0] + 0.08 * s) - up * (half[1] - 0.05 * s)
    box = pv.Cube(x_length=2 * half[0], y_length=2 * half[1], z_length=2 * half[2])
    m = np.eye(4)
    m[:3, :3] = t
    m[:3, 3] = centre
    return box.transform(m, inplace=False)


def _palm(scene: PoseScene, s: float) -> pv.PolyData:
    length_v = scene.hand_end - scene.wrist
    length = float(np.linalg.norm(length_v))
    y = length_v / max(length, 1e-12)
    r = np.eye(3) if scene.hand_rotation is None else np.asarray(scene.hand_rotation, float)
    z = r[:, 2] - (r[:, 2] @ y) * y
    if np.linalg.norm(z) < 1e-9:
        z = np.cross(y, [1.0, 0.0, 0.0] if abs(y[0]) < 0.9 else [0.0, 0.0, 1.0])
    z /= np.linalg.norm(z)
    m = np.eye(4)
    m[:3, :3] = np.column_stack([np.cross(y, z), y, z])
    m[:3, 3] = (scene.wrist + scene.hand_end) / 2
    plate = pv.Cube(x_length=0.09 * s, y_length=length, z_length=0.28 * s)
    return plate.transform(m, inplace=False)


def _triads(frames: np.ndarray, length: float) -> pv.PolyData:
    f = np.asarray(frames, dtype=float).reshape(-1, 4, 4)
    o = f[:, :3, 3]
    pts, colours = [], []
    for k, c in enumerate(((228, 26, 28), (77, 175, 74), (55, 126, 184))):
        pts.append(np.stack([o, o + length * f[:, :3, k]], axis=1))
        colours.append(np.tile(c, (f.shape[0], 1)))
    seg = np.concatenate(pts).reshape(-1, 3)
    lines = np.column_stack([np.full(seg.shape[0] // 2, 2), np.arange(seg.shape[0]).reshape(-1, 2)])
    mesh = pv.PolyData(seg, lines=lines.ravel())
    mesh.cell_data["rgb"] = np.concatenate(colours).astype(np.uint8)
    return mesh


def plot_pose(
    scene: PoseScene,
    plotter=None,
    *,
    window_size=DEFAULT_WINDOW,
    view=None,
    show_candidates: bool = False,
):
    """Draw an arm posture.

    Parameters
    ----------
    scene : PoseScene
    plotter : pyvista.Plotter, optional
        Drawn into when given, else a new one (off-screen without a display).
    window_size : (int, int)
        Of a new plotter.
    view : (3,) float, optional
        Camera direction from the scene's centre; default in front, to the arm's side
        and above.
    show_candidates : bool
        Draw the candidates' wrist frames and elbows when the scene has them (off by
        default: dozens of frames hide the hand).

    Returns
    -------
    pyvista.Plotter
    """
    pl = new_plotter(plotter, window_size)
    s = scene.scale
    if scene.skeleton_lines is not None:
        for a, b in np.asarray(scene.skeleton_lines, dtype=float).reshape(-1, 2, 3):
            pl.add_mesh(_tube(a, b, 0.03 * s), color="#7f7f7f")
    else:
        pl.add_mesh(_torso(scene, s), color="#b8bcd6", opacity=0.55, smooth_shading=False)
    for a, b, r in ((scene.shoulder, scene.elbow, 0.13), (scene.elbow, scene.wrist, 0.1)):
        pl.add_mesh(_tube(a, b, r * s), color=ARM_COLOUR, smooth_shading=True)
    for p, r in ((scene.shoulder, 0.17), (scene.elbow, 0.14), (scene.wrist, 0.11)):
        pl.add_mesh(pv.Sphere(radius=r * s, center=p), color=JOINT_COLOUR, smooth_shading=True)
    pl.add_mesh(_palm(scene, s), color=ARM_COLOUR, smooth_shading=False)
    if scene.finger_segments is not None:
        seg = np.asarray(scene.finger_segments, dtype=float).reshape(-1, 2, 3)
        rad = np.broadcast_to(
            0.03 * s if scene.finger_radius is None else scene.finger_radius, seg.shape[:1]
        )
        for (a, b), r in zip(seg, rad, strict=True):
            pl.add_mesh(_tube(a, b, float(r)), color="#d9925b", smooth_shading=True)
    if scene.object is not None:
        pl.add_mesh(
            primitive_mesh(scene.object), color=OBJECT_COLOUR, smooth_shading=True, label="object"
        )
    for k, other in enumerate(scene.other_objects):
        pl.add_mesh(
            primitive_mesh(other), color=OTHER_OBJECT_COLOUR, smooth_shading=True,
            label="other objects" if k == 0 else None,
        )  # fmt: skip
    if scene.swivel is not None:
        ring = pv.lines_from_points(scene.swivel.points())
        pl.add_mesh(ring.tube(radius=0.015 * s), color=SWIVEL_COLOUR, label="swivel circle")
        c = np.asarray(scene.swivel.center, dtype=float)
        pl.add_mesh(pv.Line(c, scene.elbow), color=SWIVEL_COLOUR, line_width=2)
        pl.add_mesh(pv.Line(scene.shoulder, scene.wrist), color="#555555", line_width=1)
        pl.add_mesh(
            pv.Sphere(radius=0.16 * s, center=scene.elbow), color=ELBOW_COLOUR, label="chosen elbow"
        )
    if show_candidates and scene.candidate_elbows is not None:
        e = np.asarray(scene.candidate_elbows, dtype=float).reshape(-1, 3)
        ok = (
            np.ones(e.shape[0], bool)
            if scene.candidate_feasible is None
            else np.asarray(scene.candidate_feasible, bool)
        )
        ok &= np.all(np.isfinite(e), axis=1)
        if np.any(ok):
            pl.add_mesh(
                pv.PolyData(e[ok]),
                color="#4d4d4d",
                point_size=7,
                render_points_as_spheres=True,
                label="candidate elbows",
            )
    if show_candidates and scene.candidate_wrist_frames is not None:
        tri = _triads(scene.candidate_wrist_frames, 0.25 * s)
        pl.add_mesh(tri, scalars="rgb", rgb=True, line_width=2)
    if scene.title:
        pl.add_text(scene.title, font_size=12, color="black")
    if pl.renderer.legend is None and any(
        x is not None for x in (scene.object, scene.swivel, scene.candidate_elbows)
    ):
        pl.add_legend(bcolor="white", border=True, size=(0.22, 0.14), loc="lower left", face=None)
    _camera(pl, scene, view)
    return pl


def _camera(pl, scene: PoseScene, view) -> None:
    t = np.eye(3) if scene.thorax is None else np.asarray(scene.thorax, dtype=float)
    lateral = t[:, 0] * (1.0 if scene.side == "left" else -1.0)
    pts = [scene.shoulder, scene.elbow, scene.wrist, scene.hand_end]
    if scene.object is not None:
        pts.append(np.asarray(scene.object.center, dtype=float))
    centre = np.mean(pts, axis=0)
    d = (0.9 * t[:, 2] + 0.8 * lateral + 0.35 * t[:, 1]) if view is None else np.asarray(view)
    d = d / np.linalg.norm(d)
    extent = max(np.ptp(np.array(pts), axis=0).max(), 2.5 * scene.scale)
    dist = 2.3 * extent
    if scene.skeleton_lines is not None:
        bones = np.asarray(scene.skeleton_lines, dtype=float).reshape(-1, 3)
        box = (bones.min(axis=0) + bones.max(axis=0)) / 2
        centre = 0.5 * (centre + box)
        dist = 1.9 * max(extent, np.ptp(bones, axis=0).max())
    pl.camera_position = [tuple(centre + dist * d), tuple(centre), tuple(t[:, 1])]


def pose_scene_from_motion(
    motion, frame: int, side: str = "right", *, skeleton: bool = True, rig=None
) -> PoseScene:
    """A `PoseScene` of one frame of a take.

    Parameters
    ----------
    motion : Motion
    frame : int
        Frame index (negative counts from the end).
    side : {"left", "right"}
    skeleton : bool
        Include every bone as thin lines (and no torso stub).
    rig : ArmRig, RigMapping, path or dict, optional
        An `ArmRig`, or a rig mapping (file) for `arm_rig_from_motion`; by default
        the arm is detected.

    Returns
    -------
    PoseScene
        With the arm's swivel circle through the elbow.
    """
    from romkit.arm.take import arm_trajectory_from_motion, resolve_arm_rig
    from romkit.skeleton import forward_kinematics

    n = motion.n_frames
    if not -n <= frame < n:
        raise IndexError(f"Frame {frame} out of range for a take of {n} frames")
    frame = frame % n
    pose = forward_kinematics(motion, end_sites=True)
    arm_rig = resolve_arm_rig(motion, side, rig, pose=pose)
    chain = arm_rig.chain
    traj = arm_trajectory_from_motion(motion, side, rig=arm_rig, pose=pose)
    lines = None
    if skeleton:
        sk = motion.skeleton
        p = pose.positions[frame]
        bones = [(p[sk.parents[j]], p[j]) for j in range(sk.n_joints) if sk.parents[j] >= 0]
        es = pose.end_sites[frame]
        bones += [(p[j], es[k]) for k, j in enumerate(sk.end_site_parents)]
        lines = np.array(bones, dtype=float).reshape(-1, 2, 3)
    sh, el, wr = (pose.positions[frame, j] for j in (chain.shoulder, chain.elbow, chain.wrist))
    return PoseScene(
        shoulder=sh,
        elbow=el,
        wrist=wr,
        hand_end=traj.hand_end[frame],
        hand_rotation=traj.segments[frame, 2],
        swivel=SwivelCircle.from_arm(sh, el, wr),
        skeleton_lines=lines,
        side=side,
        thorax=traj.thorax[frame],
        title=f"frame {frame}, {side} arm",
    )
