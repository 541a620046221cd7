"""Rules of thumb for the directional kernels' concentrations (numpy and scipy.special).

Kept apart from `romkit.rom.kernels` (which builds on scikit-learn) so that fitting a
density's table (`romkit.rom.density_fit`) imports no scikit-learn.
"""

from __future__ import annotations

import numpy as np
from scipy.special import i0e, ive

__all__ = [
    "CV_FACTORS",
    "n_effective",
    "rot_kappa_circle",
    "rot_kappa_sphere",
    "vm_kappa_estimate",
    "vmf_kappa_estimate",
]


def n_effective(w: np.ndarray) -> float:
    """Kish effective sample size ``(sum w)^2 / sum w^2``.

    Parameters
    ----------
    w : ndarray, shape (n,)
        Non-negative weights, not all zero.

    Returns
    -------
    float
    """
    return float(np.sum(w) ** 2 / np.sum(w * w))


def vmf_kappa_estimate(x: np.ndarray, w: np.ndarray) -> float:
    """Concentration of a vMF fit on S^2 (Banerjee et al. 2005 approximation).

    Parameters
    ----------
    x : ndarray, shape (n, 3)
        Unit vectors.
    w : ndarray, shape (n,)
        Weights.

    Returns
    -------
    float
        ``kappa``, at least 1e-3.
    """
    r = np.linalg.norm(np.sum(w[:, None] * x, axis=0)) / np.sum(w)
    r = min(float(r), 1.0 - 1e-9)
    return max(r * (3.0 - r * r) / (1.0 - r * r), 1e-3)


def vm_kappa_estimate(t: np.ndarray, w: np.ndarray) -> float:
    """Concentration of a von Mises fit (Best and Fisher 1981 approximation).

    Parameters
    ----------
    t : ndarray, shape (n,)
        Angles, radians.
    w : ndarray, shape (n,)
        Weights.

    Returns
    -------
    float
        ``kappa``, at least 1e-3.
    """
    r = float(np.hypot(np.sum(w * np.cos(t)), np.sum(w * np.sin(t))) / np.sum(w))
    r = min(r, 1.0 - 1e-9)
    if r < 0.53:
        k = 2 * r + r**3 + 5 * r**5 / 6
    elif r < 0.85:
        k = -0.4 + 1.39 * r + 0.43 / (1 - r)
    else:
        k = 1 / (r**3 - 4 * r**2 + 3 * r)
    return max(k, 1e-3)


def rot_kappa_sphere(kappa: float, n: float) -> float:
    """Kernel concentration ``1 / h^2`` from the rule of thumb on S^2.

    Garcia-Portugues (2013), eq. for q = 2, with ``kappa`` the data's vMF concentration:
    ``h^6 = 8 sinh^2 k / (k n ((1 + 4 k^2) sinh 2k - 2k cosh 2k))``, written with
    ``exp(-2k)`` factored out so it holds for large ``k``.

    Parameters
    ----------
    kappa : float
        The data's vMF concentration.
    n : float
        (Effective) sample size.

    Returns
    -------
    float
        The kernel concentration.
    """
    k = float(kappa)
    e2, e4 = np.exp(-2.0 * k), np.exp(-4.0 * k)
    h6 = 4.0 * (1 - e2) ** 2 / (k * n * ((1 + 4 * k * k) * (1 - e4) - 2 * k * (1 + e4)))
    return float(h6 ** (-1.0 / 3.0))


def rot_kappa_circle(kappa: float, n: float) -> float:
    """Kernel concentration ``1 / h^2`` from the rule of thumb on the circle.

    Garcia-Portugues (2013), q = 1:
    ``h^5 = 4 sqrt(pi) I0(k)^2 / (k n (2 I1(2k) + 3 k I2(2k)))`` (scaled Bessel functions).

    Parameters
    ----------
    kappa : float
        The data's von Mises concentration.
    n : float
        (Effective) sample size.

    Returns
    -------
    float
        The kernel concentration.
    """
    k = float(kappa)
    h5 = 4.0 * np.sqrt(np.pi) * i0e(k) ** 2 / (k * n * (2 * ive(1, 2 * k) + 3 * k * ive(2, 2 * k)))
    return float(h5 ** (-2.0 / 5.0))


#: Factors applied to the rule-of-thumb concentration to form the CV grid.
CV_FACTORS = np.logspace(-1.0, 2.0, 13)
