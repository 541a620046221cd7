"""Solving a `Scene` and writing its results (JSON, an animated BVH)."""

from __future__ import annotations

import logging
import os
import warnings
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from romkit.arm.costs import NaturalnessCost
from romkit.arm.model import ArmModel
from romkit.arm.swivel_cost import resolve_density_kind, resolve_limits
from romkit.arm.take import resolve_arm_rig
from romkit.dofs import ARM_DOF_NAMES
from romkit.grasp.hand import HandModel
from romkit.grasp.pipeline import GraspResult, solve_grasp
from romkit.grasp.result_motion import REACH_FRAMES, RESULT_FPS, grasp_motion
from romkit.io.atomic import FileSet, write_text
from romkit.io.bvh_write import write_bvh
from romkit.io.jsontext import json_text
from romkit.io.kinematics import standing_height
from romkit.io.motion import Motion
from romkit.scene.model import Scene

_log = logging.getLogger(__name__)

__all__ = [
    "REACH_FRAMES",
    "RESULT_FORMAT_VERSION",
    "RESULT_FPS",
    "SceneSolution",
    "format_solution",
    "grasp_motion",
    "result_dict",
    "solve_scene",
    "write_results",
]

#: Version of the result.json layout (docs/scene-format.md, "Results"); bumped when a
#: key changes meaning or goes away.
RESULT_FORMAT_VERSION = 1


class SceneSolution:
    """A solved scene: the result of each arm tried, and the winner."""

    def __init__(self, scene: Scene, results: dict[str, GraspResult], body_motion: Motion | None):
        self.scene = scene
        self.results = results
        self.body_motion = body_motion
        ok = [r for r in results.values() if r.success]
        self.best: GraspResult = (
            min(ok, key=lambda r: r.cost) if ok else next(iter(results.values()))
        )

    @property
    def success(self) -> bool:
        return self.best.success


def _read_body_motion(scene: Scene) -> Motion | None:
    """The take of a skeleton body (read once for both arms), None for an anthropometric one."""
    if scene.body.kind != "skeleton":
        return None
    from romkit.io.reader import read_motion

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return read_motion(scene.body.skeleton)


def _body(scene: Scene, side: str, motion: Motion | None) -> tuple[ArmModel, float]:
    body = scene.body
    if motion is not None:
        if not 0 <= body.frame < motion.n_frames:
            raise ValueError(
                f"body.frame: expected a frame of {body.skeleton} (0 to {motion.n_frames - 1}), "
                f"got {body.frame}"
            )
        rig = resolve_arm_rig(motion, side, body.rig)
        arm = ArmModel.from_skeleton(
            motion, side, body.frame, mass=body.mass, sex=body.sex, rig=rig
        )
        height = rig.calibration.height() if rig.calibration is not None else None
        return arm, standing_height(motion.skeleton) if height is None else height
    arm = ArmModel.from_anthropometry(
        body.stature, body.mass, body.sex, side, shoulder=body.shoulder(side)
    )
    return arm, float(body.stature)


def solve_scene(scene: Scene, *, rom=None) -> SceneSolution:
    """Solve a scene's grasp with each arm it names; the better arm wins.

    Parameters
    ----------
    scene : Scene
    rom : RomModel, optional
        Overrides the scene's model (default: the scene's, else romkit's shipped one).
    """
    from romkit.rom.model import RomModel

    if rom is None:
        rom = RomModel.load(scene.rom) if scene.rom else RomModel.default()
    sides = ("left", "right") if scene.arm_side == "both" else (scene.arm_side,)
    primitive = scene.grasp_object.to_primitive()
    point, normal = scene.grasp_point()
    limits = resolve_limits(scene.solver.limits, rom)
    results = {}
    body_motion = _read_body_motion(scene)
    for side in sides:
        arm, stature = _body(scene, side, body_motion)
        cost = NaturalnessCost(
            arm, limits, dict(scene.cost.weights), preset=scene.cost.preset, density=rom,
            density_kind=resolve_density_kind(scene.cost.density, rom),
        )  # fmt: skip
        hand = HandModel.from_stature(stature, side=side)
        c, s = scene.candidates, scene.solver
        results[side] = solve_grasp(
            arm, cost, primitive, point, normal, scene.grasp.type, hand, limits=limits,
            axes=tuple(c.axes), range_rad=tuple(c.range), step_rad=c.step, method=s.method,
            n_scan=max(int(s.scan), 8), n_basins=s.basins, tol=s.tolerance,
            max_iter=s.max_iterations,
        )  # fmt: skip
        x = results[side]
        _log.info(
            "%s arm: %s", side, f"cost {x.cost:.4g}" if x.success else f"no grasp ({x.reason})"
        )
    return SceneSolution(scene, results, body_motion)


def _vec(a) -> list[float]:
    return [round(float(x), 9) for x in np.ravel(a)]


def _candidate_rows(r: GraspResult) -> list[dict[str, Any]]:
    rows = []
    for i in range(r.n_candidates):
        row = {
            "index": i,
            "axis": str(r.candidate_axis[i]),
            "angle_deg": round(float(np.degrees(r.candidate_angle[i])), 6),
            "feasible": bool(r.feasible[i]),
            "reason": r.reasons[i],
            "hand_penetration_mm": round(1000 * float(np.ravel(r.hand.penetration)[i]), 3),
            "hand_complete": bool(np.ravel(r.hand.complete)[i]),
        }
        if r.search.feasible[i]:
            row["phi_deg"] = round(float(np.degrees(r.search.phi[i])), 6)
            row["cost"] = float(r.search.cost[i])
            row["terms"] = {k: float(v[i]) for k, v in r.search.terms.items()}
        rows.append(row)
    return rows


def result_dict(solution: SceneSolution) -> dict[str, Any]:
    """The JSON-able result: the winner, every candidate, and each arm tried.

    Lengths in metres, angles in degrees.
    """
    r = solution.best
    out: dict[str, Any] = {
        "format": "romkit-grasp-result",
        "format_version": RESULT_FORMAT_VERSION,
        "success": r.success,
        "reason": r.reason,
        "units": {"length": "m", "angle": "deg"},
        "scene": str(solution.scene.path) if solution.scene.path else None,
        "arm": r.side,
        "grasp": {
            "object": solution.scene.grasp.object,
            "type": r.grasp_type,
            "point": _vec(r.point),
            "normal": _vec(r.normal),
            "frame": [_vec(row) for row in r.frame],
        },
        "arms_tried": {
            side: {"success": x.success, "reason": x.reason, "cost": x.cost if x.success else None}
            for side, x in solution.results.items()
        },
    }
    if r.success:
        i = r.best
        s = r.search
        out["winner"] = {
            "candidate": i,
            "axis": str(r.candidate_axis[i]),
            "angle_deg": float(np.degrees(r.candidate_angle[i])),
            "phi_deg": float(np.degrees(s.phi[i])),
            "angles_deg": {n: float(np.degrees(a)) for n, a in zip(ARM_DOF_NAMES, s.angles[i],
                                                                  strict=True)},
            "shoulder": _vec(r.arm.shoulder),
            "elbow": _vec(s.elbow[i]),
            "wrist": _vec(r.poses.position[i]),
            "hand_rotation": [_vec(row) for row in r.poses.rotation[i]],
            "finger_angles_deg": _vec(np.degrees(np.asarray(r.hand.finger_angles)[i])),
            "cost": float(s.cost[i]),
            "terms": {k: float(v[i]) for k, v in s.terms.items()},
            "iterations": int(s.iterations[i]),
        }  # fmt: skip
    out["candidates"] = _candidate_rows(r)
    return out


#: What draws a picture of a solved scene: ``writer(solution, path)``.
PictureWriter = Callable[["SceneSolution", Path], object]


def write_results(
    solution: SceneSolution,
    directory: str | os.PathLike,
    *,
    render: PictureWriter | None = None,
    pictures: Mapping[str, tuple[str | os.PathLike, PictureWriter]] | None = None,
    overwrite: bool = True,
) -> dict[str, Path]:
    """Write a run's files as one set: result.json, result.bvh and any pictures.

    Parameters
    ----------
    solution : SceneSolution
    directory : str or path-like
        The output folder (made if missing).
    render : callable, optional
        ``render(solution, path)`` draws the posture as PNG: needed when the scene
        asks for ``output.render`` (`romkit grasp` passes pyvista's).
    pictures : mapping of str to (path, callable), optional
        More pictures of the set, by name (``romkit grasp --render/--plot-cost``).
    overwrite : bool, default True
        Whether an earlier run's files of the set may be replaced or removed; False
        raises `FileExistsError` when any of them exists, and writes nothing
        (``romkit grasp`` without ``--force``).

    Returns
    -------
    dict of str to Path
        What was written: ``"json"``, ``"bvh"``, ``"render"`` and the `pictures` names.

    Notes
    -----
    result.json is written when ``output.json`` is true (success or not); result.bvh
    (when ``output.bvh``) and the pictures only when a grasp was found. The files are a
    set (`romkit.io.atomic.FileSet`): written together, files of the set this run does
    not write (an earlier run's result.bvh beside a failed run's result.json) are
    removed, and an error or interrupt leaves the previous set. Outputs must be
    regular files or new paths. result.bvh is in metres at `RESULT_FPS` (see
    docs/blender.md), whatever the unit and frame rate of a skeleton body's take.
    """
    out = Path(directory)
    o = solution.scene.output
    targets: dict[str, tuple[Path, Callable[[Path], object]]] = {}
    text = json_text(result_dict(solution), str(out / "result.json"), indent=2)
    if o.json:
        targets["json"] = (out / "result.json", lambda p: write_text(p, text))
    drawn: dict[str, tuple[Path, PictureWriter]] = {}
    if o.render is not None:
        name = o.render
        if Path(name).name != name or not name.lower().endswith(".png"):
            raise ValueError(f"output.render: expected a PNG file name, got {name!r}")
        if render is None:
            raise ValueError("output.render: no renderer given to write_results(render=...)")
        drawn["render"] = (out / name, render)
    for key, (path, writer) in (pictures or {}).items():
        drawn[key] = (Path(path), writer)
    if solution.success:
        if o.bvh:
            motion = grasp_motion(solution)
            targets["bvh"] = (out / "result.bvh", lambda p: write_bvh(motion, p, unit="m"))
        for key, (path, writer) in drawn.items():
            targets[key] = (path, lambda p, w=writer: w(solution, p))
    out.mkdir(parents=True, exist_ok=True)
    members = [out / "result.json", out / "result.bvh", *(p for p, _ in drawn.values())]
    with FileSet(members, overwrite=overwrite) as files:
        for path, write in targets.values():
            files.write(path, write)
    return {key: path for key, (path, _) in targets.items()}


def format_solution(solution: SceneSolution) -> str:
    """The candidate table and the winner, as `romkit grasp` prints them."""
    r = solution.best
    lines = [
        f"{solution.scene.path or '<scene>'}: {r.grasp_type} grasp of "
        f"{solution.scene.grasp.object!r} with the {r.side} arm"
    ]
    for side, x in solution.results.items():
        if x is not r:
            state = f"cost {x.cost:.4g}" if x.success else x.reason
            lines.append(f"  ({side} arm: {state})")
    terms = list(r.search.terms)
    widths = [max(10, len(t)) for t in terms]
    head = "  cand  axis  angle  feasible      phi     cost  " + "  ".join(
        f"{t:>{w}}" for t, w in zip(terms, widths, strict=True)
    )
    lines.append(head)
    for i in range(r.n_candidates):
        mark = "*" if i == r.best else " "
        ang = np.degrees(r.candidate_angle[i])
        if r.feasible[i]:
            vals = "  ".join(
                f"{r.search.terms[t][i]:{w}.4g}" for t, w in zip(terms, widths, strict=True)
            )
            lines.append(
                f" {mark}{i:4d}  {r.candidate_axis[i]:>4} {ang:6.0f}  yes     "
                f"{np.degrees(r.search.phi[i]):7.1f} {r.search.cost[i]:8.4g}  {vals}"
            )
        else:
            lines.append(
                f" {mark}{i:4d}  {r.candidate_axis[i]:>4} {ang:6.0f}  no      {r.reasons[i]}"
            )
    if not r.success:
        lines.append(f"no grasp: {r.reason}")
        return "\n".join(lines)
    i = r.best
    deg = np.degrees(r.search.angles[i])
    turn = f"{r.candidate_axis[i]} {np.degrees(r.candidate_angle[i]):.0f} deg"
    lines.append(
        f"winner: candidate {i} ({turn}), swivel {np.degrees(r.search.phi[i]):.1f} deg, "
        f"cost {r.search.cost[i]:.4g}"
    )
    lines.append(
        "  angles (deg): "
        + ", ".join(f"{n} {a:.1f}" for n, a in zip(ARM_DOF_NAMES, deg, strict=True))
    )
    lines.append(f"  elbow {np.round(r.search.elbow[i], 4).tolist()} m, wrist "
                 f"{np.round(r.poses.position[i], 4).tolist()} m")  # fmt: skip
    return "\n".join(lines)
