"""Log normalisers of the directional kernels (numpy and scipy.special only).

Kept apart from `romkit.rom.kernels` (which builds on scikit-learn) so that evaluating a
stored density table (`romkit.rom.table`) imports neither scikit-learn nor scipy.stats.
"""

from __future__ import annotations

import numpy as np
from scipy.special import i0e

__all__ = ["LOG_2PI", "LOG_4PI", "log_vm_norm", "log_vmf_norm"]

LOG_2PI = float(np.log(2.0 * np.pi))
LOG_4PI = float(np.log(4.0 * np.pi))


def log_vmf_norm(kappa) -> np.ndarray:
    """Log normaliser of the vMF density on S^2, stable for every ``kappa >= 0``.

    Parameters
    ----------
    kappa : array-like, shape (...)
        Concentrations, ``>= 0``.

    Returns
    -------
    ndarray, shape (...)
        ``log C`` such that ``C exp(kappa (mu . x - 1))`` integrates to 1 over the
        sphere: ``log(kappa) - log(2 pi) - log(1 - exp(-2 kappa))``, and
        ``-log(4 pi)`` at ``kappa = 0``.
    """
    k = np.asarray(kappa, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.log(k) - LOG_2PI - np.log(-np.expm1(-2.0 * k))
    return np.where(k > 0, out, -LOG_4PI)


def log_vm_norm(nu) -> np.ndarray:
    """Log normaliser of the von Mises kernel written as ``exp(nu (cos t - 1))``.

    Parameters
    ----------
    nu : array-like, shape (...)
        Concentrations, ``>= 0``.

    Returns
    -------
    ndarray, shape (...)
        ``-log(2 pi I0e(nu))``, with ``I0e`` the exponentially scaled Bessel function,
        so that the kernel integrates to 1 over the circle.
    """
    return -LOG_2PI - np.log(i0e(np.asarray(nu, dtype=float)))
