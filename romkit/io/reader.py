"""Read any supported motion file by its extension."""

from __future__ import annotations

import logging
import os
from pathlib import Path

from romkit.io.motion import Motion

__all__ = ["read_motion"]

_log = logging.getLogger(__name__)


def read_motion(
    path: str | os.PathLike,
    amc: str | os.PathLike | None = None,
    *,
    strict: bool = False,
    unit: str = "auto",
) -> Motion:
    """Read a BVH file, or an ASF/AMC pair.

    Parameters
    ----------
    path : str or path-like
        A ``.bvh`` file, an ``.amc`` file (its skeleton is the ``.asf`` beside it
        named by the subject number, ``01_01.amc`` -> ``01.asf``), or an ``.asf``
        file together with `amc` (alone, an ``.asf`` gives its skeleton with no
        frames).
    amc : str or path-like, optional
        The AMC file when `path` is an ASF file.
    strict : bool
        BVH only: frame-count mismatches are errors.
    unit : str
        Length unit or ``"auto"``.
    """
    from romkit.io.bvh import read_bvh

    p = Path(path)
    _log.debug("reading %s", p)
    ext = p.suffix.lower()
    if ext == ".bvh":
        m = read_bvh(p, strict=strict, unit=unit)
        _log.info("%s: %d joints, %d frames, unit %s", p, m.skeleton.n_joints, m.n_frames, m.unit)
        return m
    if ext in (".asf", ".amc"):
        from romkit.io.asf import read_asf_amc
    if ext == ".asf":
        if amc is None:
            from romkit.io.asf import read_asf_skeleton

            return read_asf_skeleton(p, unit=unit)  # the skeleton alone, no frames
        return read_asf_amc(p, amc, unit=unit)
    if ext == ".amc":
        asf = _asf_for(p)
        return read_asf_amc(asf, p, unit=unit)
    raise ValueError(f"{p}: expected a .bvh, .amc or .asf file, got {ext or 'no extension'!r}")


def _asf_for(amc: Path) -> Path:
    subject = amc.stem.split("_")[0]
    candidates = [amc.with_name(subject + ".asf"), amc.with_suffix(".asf")]
    candidates += (
        sorted(amc.parent.glob("*.asf")) if len(list(amc.parent.glob("*.asf"))) == 1 else []
    )
    for c in candidates:
        if c.exists():
            return c
    raise ValueError(
        f"{amc}: no skeleton file found for this AMC (looked for "
        f"{', '.join(dict.fromkeys(str(c.name) for c in candidates[:2]))})"
    )
