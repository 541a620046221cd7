"""Synthetic takes with ground truth: a BVH and its ``.truth.json``.

`generate_take` builds a take of the CMU-like body (`romkit.synth.body`) whose
explored arm(s) move through a known `SyntheticROM` (`romkit.synth.explore`):
the measured angles (true posture plus noise) are set with
`romkit.arm.write_angles.motion_with_arm_angles` on the rest-pose rig
(`arm_rig_from_skeleton`, rest twist 0), so that
``arm_angles_from_motion(m, side, rig=arm_rig_from_skeleton(m.skeleton, side))``
returns them again, up to the decimals written. The trunk sways a few degrees
(the angles are relative to the thorax, so they are unaffected); an arm that
does not explore holds `IDLE_ARM` still.

Random streams: ``numpy.random.SeedSequence(seed).spawn(3)`` gives the left
arm, the right arm and the trunk their own generator, so a take is a function
of its arguments alone, and the right arm of ``side="both"`` is the right arm
of ``side="right"`` with the same seed.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from romkit.arm.angles import ARM_DOF_NAMES
from romkit.arm.rig import arm_rig_from_skeleton
from romkit.arm.write_angles import motion_with_arm_angles
from romkit.io.atomic import FileSet, write_text
from romkit.io.bvh_write import write_bvh
from romkit.io.jsontext import json_text
from romkit.io.motion import Motion
from romkit.io.rotations import quat_from_euler
from romkit.synth.body import rest_motion, synthetic_skeleton
from romkit.synth.explore import Exploration, explore_arm, latent_signals
from romkit.synth.rom import SyntheticROM

__all__ = [
    "IDLE_ARM",
    "TRUNK_SWAY",
    "TRUTH_FORMAT",
    "generate_take",
    "read_truth",
    "synthetic_arm_angles",
    "truth_path",
    "write_take",
]

TRUTH_FORMAT = "romkit-synth-truth"
#: Posture of an arm that does not explore, radians (relaxed, elbow slightly bent).
IDLE_ARM = np.radians([10.0, 10.0, 0.0, 20.0, 0.0, 0.0, 0.0])
#: Largest trunk sway (LowerBack and Spine, each axis), radians.
TRUNK_SWAY = float(np.radians(4.0))

_SIDES = {"left": ("left",), "right": ("right",), "both": ("left", "right")}
_STREAM = {"left": 0, "right": 1, "trunk": 2}


def _sides(side: str) -> tuple[str, ...]:
    try:
        return _SIDES[side]
    except KeyError:
        raise ValueError(f"Expected `side` in {sorted(_SIDES)}, got {side!r}") from None


def _check(n_frames: int, frame_rate: float) -> tuple[int, float]:
    if int(n_frames) != n_frames or n_frames < 1:
        raise ValueError(f"Expected a positive whole `n_frames`, got {n_frames!r}")
    fr = float(frame_rate)
    if not (np.isfinite(fr) and fr > 0):
        raise ValueError(f"Expected a positive `frame_rate`, got {frame_rate!r}")
    return int(n_frames), fr


def _streams(seed: int) -> dict[str, np.random.Generator]:
    seqs = np.random.SeedSequence(int(seed)).spawn(len(_STREAM))
    return {k: np.random.default_rng(seqs[i]) for k, i in _STREAM.items()}


def synthetic_arm_angles(
    rom: SyntheticROM | None = None,
    n_frames: int = 2400,
    frame_rate: float = 120.0,
    *,
    side: str = "right",
    seed: int = 0,
    exploration: Exploration | None = None,
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The true and measured angles that `generate_take` puts on each exploring arm.

    Parameters are those of `generate_take`.

    Returns
    -------
    dict of str to (ndarray, ndarray)
        Side -> ``(clean, measured)``, each shape (n_frames, 7), radians: the
        postures inside the ROM and those plus the noise.
    """
    rom = SyntheticROM() if rom is None else rom
    n_frames, frame_rate = _check(n_frames, frame_rate)
    rngs = _streams(seed)
    return {s: explore_arm(rom, n_frames, frame_rate, rngs[s], exploration) for s in _sides(side)}


def _trunk_sway(motion: Motion, rng: np.random.Generator) -> Motion:
    sk = motion.skeleton
    z = latent_signals(rng, motion.n_frames, motion.frame_rate, 6, 0.05, 0.3)
    ang = TRUNK_SWAY * np.tanh(z / 2.0)
    q = motion.quaternions.copy()
    for k, name in enumerate(("LowerBack", "Spine")):
        q[:, sk.index(name)] = quat_from_euler(ang[:, 3 * k : 3 * k + 3], "ZYX")
    return motion.replace(quaternions=q)


def generate_take(
    rom: SyntheticROM | None = None,
    n_frames: int = 2400,
    frame_rate: float = 120.0,
    *,
    side: str = "right",
    seed: int = 0,
    exploration: Exploration | None = None,
) -> tuple[Motion, dict]:
    """A synthetic take whose arm(s) explore a known ROM, and its ground truth.

    Parameters
    ----------
    rom : SyntheticROM, optional
        The truth; `SyntheticROM()` (JARM 1995 box, default swing cone and
        twist range, 1 deg noise) by default.
    n_frames : int
    frame_rate : float
        Frames per second.
    side : {"right", "left", "both"}
        The arm(s) that explore.
    seed : int
        Seed of every random draw.
    exploration : Exploration, optional
        Style and frequency band of the exploration; `Exploration()` by default.

    Returns
    -------
    motion : Motion
        The take, metres, file unit cm (``unit="cm"``, ``scale=0.01``).
    truth : dict
        JSON-ready: ``format``, ``version``, ``seed``, ``sides``, ``n_frames``,
        ``frame_rate``, ``dof_names``, ``rom`` (`SyntheticROM.to_dict`, with the
        noise ``sigma_rad``), ``exploration``, ``idle_arm_rad`` and
        ``trunk_sway_rad``.
    """
    rom = SyntheticROM() if rom is None else rom
    ex = Exploration() if exploration is None else exploration
    n_frames, frame_rate = _check(n_frames, frame_rate)
    sides = _sides(side)
    angles = synthetic_arm_angles(rom, n_frames, frame_rate, side=side, seed=seed, exploration=ex)
    sk = synthetic_skeleton()
    motion = _trunk_sway(rest_motion(n_frames, frame_rate, sk), _streams(seed)["trunk"])
    for s in ("left", "right"):
        v = angles[s][1] if s in sides else np.broadcast_to(IDLE_ARM, (n_frames, 7))
        motion = motion_with_arm_angles(motion, s, v, rig=arm_rig_from_skeleton(sk, s))
    truth = {
        "format": TRUTH_FORMAT,
        "version": 1,
        "seed": int(seed),
        "sides": list(sides),
        "n_frames": n_frames,
        "frame_rate": frame_rate,
        "dof_names": list(ARM_DOF_NAMES),
        "angles": (
            "measured = posture + noise; read them with romkit.arm.take.arm_angles_from_motion"
            "(motion, side, rig=arm_rig_from_skeleton(motion.skeleton, side))"
        ),
        "rom": rom.to_dict(),
        "exploration": ex.to_dict(),
        "idle_arm_rad": IDLE_ARM.tolist(),
        "trunk_sway_rad": TRUNK_SWAY,
    }
    return motion, truth


def truth_path(bvh_path: str | os.PathLike) -> Path:
    """``<name>.truth.json`` beside ``<name>.bvh``."""
    p = Path(bvh_path)
    return p.with_name(p.stem + ".truth.json")


def write_take(
    path: str | os.PathLike,
    rom: SyntheticROM | None = None,
    n_frames: int = 2400,
    frame_rate: float = 120.0,
    *,
    side: str = "right",
    seed: int = 0,
    exploration: Exploration | None = None,
    precision: int = 4,
    overwrite: bool = True,
) -> tuple[Path, Path]:
    """Generate a take and write it as BVH (cm) with its ``.truth.json``, atomically.

    Parameters
    ----------
    path : str or path-like
        The BVH file; the truth goes to `truth_path` of it. Its folder must exist.
    rom, n_frames, frame_rate, side, seed, exploration
        As in `generate_take`.
    precision : int
        Decimals of the BVH angles in degrees (4: a resolution of 1.7e-6 rad,
        far below the default noise of 1 deg).
    overwrite : bool
        Whether existing files may be replaced (default True); False keeps them and
        raises `FileExistsError` before writing anything. The two files are written as
        a set (`romkit.io.atomic.FileSet`): both or neither.

    Returns
    -------
    bvh, truth : Path
    """
    motion, truth = generate_take(
        rom, n_frames, frame_rate, side=side, seed=seed, exploration=exploration
    )
    bvh = Path(path)
    truth["bvh"] = {"file": bvh.name, "unit": "cm", "angle_decimals_deg": int(precision)}
    out = truth_path(bvh)
    text = json_text(truth, str(out), indent=2)
    with FileSet([bvh, out], overwrite=overwrite) as files:
        files.write(bvh, lambda p: write_bvh(motion, p, unit="cm", precision=int(precision)))
        files.write(out, lambda p: write_text(p, text))
    return bvh, out


def read_truth(path: str | os.PathLike) -> tuple[SyntheticROM, dict]:
    """Read a ``.truth.json`` (or the truth beside a ``.bvh``).

    Returns
    -------
    rom : SyntheticROM
    truth : dict
        The whole file.

    Raises
    ------
    ValueError
        If the file is not a synthetic-take truth.
    """
    p = Path(path)
    if p.suffix.lower() == ".bvh":
        p = truth_path(p)
    with open(p, encoding="utf-8") as fh:
        truth = json.load(fh)
    if not isinstance(truth, dict) or truth.get("format") != TRUTH_FORMAT:
        raise ValueError(f"{p}: expected a {TRUTH_FORMAT!r} file")
    return SyntheticROM.from_dict(truth["rom"]), truth
