"""`SwingTwistTable`: a fitted swing-twist density evaluated from its table (numpy only).

Grasp synthesis and scoring only evaluate stored densities, so a loaded `RomModel`
holds one of these per joint; the scikit-learn estimator `SwingTwistDensity` (whose
import brings in scikit-learn and scipy.stats) is built from the same state only when
asked for (`RomModel.densities_`). Both evaluate the same table with the same code.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from romkit.rom.grid import SwingTwistGrid, interpolate_log

__all__ = ["SwingTwistTable"]

_CHUNK = 1 << 16


@dataclass(frozen=True, eq=False)
class SwingTwistTable:
    """Log density table of a ball joint in swing-twist coordinates.

    Parameters
    ----------
    table : ndarray, float32, shape (n_theta + 2, n_phi + 1, n_tau + 1)
        Log density table (`romkit.rom.grid.smooth_table`).
    grid : SwingTwistGrid
        Its grid.
    frame : ndarray, shape (3, 3)
        Bone frame (rows ``e1, e2, axis``) of the table's ``(theta, phi)``.
    singular_tol : float
        Rotations whose swing is within this of pi (radians) evaluate to NaN.
    """

    table: np.ndarray
    grid: SwingTwistGrid
    frame: np.ndarray
    singular_tol: float

    def __post_init__(self) -> None:
        g = self.grid
        expect = (g.n_theta + 2, g.n_phi + 1, g.n_tau + 1)
        if self.table.shape != expect:
            raise ValueError(f"Expected `table` to have shape {expect}, got {self.table.shape}")
        if self.frame.shape != (3, 3):
            raise ValueError(f"Expected `frame` to have shape (3, 3), got {self.frame.shape}")

    @classmethod
    def from_state(cls, state: Mapping[str, Any]) -> SwingTwistTable:
        """The table of a `SwingTwistDensity.get_state` output (arrays may come from a file).

        Parameters
        ----------
        state : mapping
            ``"params"`` (with ``kind``, ``grid``, ``singular_tol``), ``"table"``, ``"frame"``.

        Returns
        -------
        SwingTwistTable
        """
        p = state["params"]
        if p.get("kind") != "SwingTwistDensity":
            raise ValueError(f"Expected a SwingTwistDensity state, got kind {p.get('kind')!r}")
        return cls(
            np.asarray(state["table"], dtype=np.float32),
            SwingTwistGrid(*p["grid"]),
            np.asarray(state["frame"], dtype=float),
            float(p["singular_tol"]),
        )

    def score_samples(self, q: np.ndarray) -> np.ndarray:
        """Log density at rotations, per steradian per radian; NaN where singular.

        Parameters
        ----------
        q : ndarray, shape (n, 4)
            Quaternions, scalar-last (need not be normalised).

        Returns
        -------
        ndarray, shape (n,)
        """
        out = np.empty(q.shape[0])
        f = self.frame
        tol = np.sin(0.5 * self.singular_tol)
        for s in range(0, q.shape[0], _CHUNK):  # chunks keep the temporaries in cache
            c = q[s : s + _CHUNK]
            w = c[:, 3]
            cx, cy, cz = c[:, 0], c[:, 1], c[:, 2]
            # vector part in the bone frame (bone axis = z); elementwise, no BLAS call
            x = f[0, 0] * cx + f[0, 1] * cy + f[0, 2] * cz
            y = f[1, 0] * cx + f[1, 1] * cy + f[1, 2] * cz
            z = f[2, 0] * cx + f[2, 1] * cy + f[2, 2] * cz
            n2 = x * x + y * y + z * z + w * w
            theta = np.arccos(np.clip(1.0 - 2.0 * (x * x + y * y) / n2, -1.0, 1.0))
            phi = np.arctan2(y * z - w * x, x * z + w * y)
            tau = 2.0 * np.arctan2(z, w)
            r = interpolate_log(self.table, self.grid, theta, phi, tau)
            r[z * z + w * w < tol * tol * n2] = np.nan
            out[s : s + _CHUNK] = r
        return out

    def score_swing_twist(self, d_bone: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Log density at bone-frame swing directions and twists; NaN where `tau` is NaN.

        Parameters
        ----------
        d_bone : ndarray, shape (n, 3)
            Unit swing directions in the bone frame.
        tau : ndarray, shape (n,)
            Twists, radians.

        Returns
        -------
        ndarray, shape (n,)
        """
        sing = ~np.isfinite(tau)
        t = np.where(sing, 0.0, tau)
        theta = np.arccos(np.clip(d_bone[:, 2], -1.0, 1.0))
        phi = np.arctan2(d_bone[:, 1], d_bone[:, 0])
        r = interpolate_log(self.table, self.grid, theta, phi, t)
        r[sing] = np.nan
        return r
