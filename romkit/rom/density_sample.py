"""Drawing rotations from a fitted `SwingTwistDensity` (`romkit.rom.density`)."""

from __future__ import annotations

from typing import Any

import numpy as np

from romkit.rom.sphere import rotate_z_to
from romkit.rom.swing_twist import quat_from_swing_twist

__all__ = ["sample_density"]


def sample_density(density: Any, n_samples: int, random_state=None) -> np.ndarray:
    """Draw rotations from a fitted swing-twist density.

    With the statistics (``density.stats_``) this is exact for the binned KDE: a bin by
    weight, then the kernels around its centre. Without them, cells are drawn from the
    table and jittered uniformly inside.

    Parameters
    ----------
    density : SwingTwistDensity
        Fitted (``grid_``, ``table_``, ``frame_``, ``stats_``, ``bandwidth_``,
        ``twist_bandwidth_``).
    n_samples : int
        How many.
    random_state : int, numpy.random.Generator or None
        Seed of `numpy.random.default_rng`.

    Returns
    -------
    ndarray, shape (n_samples, 4)
        Quaternions, scalar-last.
    """
    rng = np.random.default_rng(random_state)
    g = density.grid_
    th, ph, ta = g.centres()
    dt, dp, du = g.spacing
    if density.stats_ is None:
        lt = density.table_[1:-1, :-1, :-1].astype(float)
        p = (np.exp(lt - lt.max()) * np.sin(th)[:, None, None]).reshape(-1)
        i, j, k = np.unravel_index(rng.choice(p.shape[0], size=n_samples, p=p / p.sum()),
                                   g.shape)  # fmt: skip
        z = rng.uniform(np.cos(th[i] + dt / 2), np.cos(th[i] - dt / 2))
        phi = ph[j] + rng.uniform(-dp / 2, dp / 2, n_samples)
        r = np.sqrt(1.0 - z * z)
        d = np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1) @ density.frame_
        tau = ta[k] + rng.uniform(-du / 2, du / 2, n_samples)
        return quat_from_swing_twist(d, tau, density.frame_[2])
    p = density.stats_.counts.reshape(-1)
    i, j, k = np.unravel_index(rng.choice(p.shape[0], size=n_samples, p=p / p.sum()),
                               g.shape)  # fmt: skip
    mu = np.stack([np.sin(th[i]) * np.cos(ph[j]), np.sin(th[i]) * np.sin(ph[j]),
                   np.cos(th[i])], axis=1)  # fmt: skip
    from scipy.stats import vonmises_fisher  # sampling only: scipy.stats is slow to import

    z = vonmises_fisher([0.0, 0.0, 1.0], density.bandwidth_).rvs(n_samples, random_state=rng)
    d = rotate_z_to(np.reshape(z, (n_samples, 3)), mu) @ density.frame_
    tau = ta[k] + rng.vonmises(0.0, density.twist_bandwidth_, n_samples)
    return quat_from_swing_twist(d, tau, density.frame_[2])
