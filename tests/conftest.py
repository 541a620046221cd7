"""Shared fixtures: where the real motion-capture files are."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
SAMPLES = REPO / "mocap_samples"


def mocap_root() -> Path:
    """`../shared/mocap` beside the checkout, or $ROMKIT_MOCAP."""
    env = os.environ.get("ROMKIT_MOCAP")
    return Path(env) if env else REPO.parent / "shared" / "mocap"


MOCAP = mocap_root()
HAVE_MOCAP = (MOCAP / "SOURCES.md").exists()
needs_mocap = pytest.mark.skipif(
    not HAVE_MOCAP, reason=f"real mocap files not found at {MOCAP} (set ROMKIT_MOCAP)"
)


def shared(rel: str) -> Path:
    """Path of a file in the shared mocap folder; skips the test if it is absent."""
    p = MOCAP / rel
    if not p.exists():
        pytest.skip(f"{p} not found (real mocap files are read from ../shared/mocap)")
    return p


def all_shared_bvh() -> list[str]:
    """Relative paths of every BVH in the shared folder (empty if absent)."""
    if not HAVE_MOCAP:
        return []
    return sorted(str(p.relative_to(MOCAP)) for p in MOCAP.rglob("*.bvh"))


def assert_takes_match(got: Path, want: Path, decimals: int) -> None:
    """Two BVH takes are the same motion, to the resolution of `decimals` printed decimals.

    Rotations are compared as rotations (an Euler angle of 180 deg equals -180, -0 equals
    0), not as text: the last printed digit may differ between numpy/scipy versions.
    Each of a joint's three angles is rounded to half a unit of the last decimal, and two
    independent roundings differ by at most one unit, so the rotations differ by at most
    three units of the last decimal (the sum of the three angles' errors). Positions are
    printed to 1e-7 m or finer (`write_bvh`), so lengths agree to 1e-7 m.
    """
    from scipy.spatial.transform import Rotation

    from romkit.io import read_bvh

    a, b = read_bvh(got), read_bvh(want)
    step = 10.0**-decimals
    assert a.skeleton.names == b.skeleton.names, got.name
    assert a.n_frames == b.n_frames and a.frame_time == pytest.approx(b.frame_time, rel=1e-12)
    np.testing.assert_allclose(a.skeleton.offsets, b.skeleton.offsets, atol=1e-7)
    np.testing.assert_allclose(a.translations, b.translations, atol=1e-7)
    ra = Rotation.from_quat(a.quaternions.reshape(-1, 4))
    rb = Rotation.from_quat(b.quaternions.reshape(-1, 4))
    worst = np.degrees((ra.inv() * rb).magnitude()).max()
    assert worst <= 3 * step, f"{got.name}: rotations differ by up to {worst:.3g} deg"


def assert_json_close(got, want, rtol: float = 1e-9, path: str = "") -> None:
    """JSON data equal, its floats to `rtol` (values of numpy/scipy arithmetic)."""
    if isinstance(want, float) or isinstance(got, float):
        assert got == pytest.approx(want, rel=rtol, abs=1e-300), path
    elif isinstance(want, dict):
        assert isinstance(got, dict) and got.keys() == want.keys(), path
        for k in want:
            assert_json_close(got[k], want[k], rtol, f"{path}.{k}")
    elif isinstance(want, list):
        assert isinstance(got, list) and len(got) == len(want), path
        for i, (x, y) in enumerate(zip(got, want, strict=True)):
            assert_json_close(x, y, rtol, f"{path}[{i}]")
    else:
        assert got == want, path
