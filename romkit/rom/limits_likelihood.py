"""Learnt joint limits, the model: the likelihood of one angle's samples given its endpoints.

Model
-----
The samples ``x_1..x_n`` of one angle (radians) are taken to be a uniform motion over an
interval ``[L, U]`` seen through Gaussian measurement noise of standard deviation
``sigma``, plus a small fraction of outliers (marker swaps, flipped labels, bad frames)::

    p(x | L, U, sigma) = (1 - eps) * [Phi((U - x)/sigma) - Phi((L - x)/sigma)] / (U - L)
                         + eps / (B - A)

``Phi`` is the standard normal CDF. ``eps`` (``outlier_fraction``, fixed, default 1e-3)
is the weight of a broad uniform over the angle's physical bounds ``[A, B]`` (the domain
of the representation, see `romkit.arm.angles`): an outlier costs a constant
``log(eps / (B - A))`` wherever it is, so far-away samples do not drag the endpoints.
The outlier density is taken as that constant even outside ``[A, B]`` (which data of the
angle representation never reaches), so the likelihood is finite for any finite ``x``.

End-range dwell (``dwell=True``)
--------------------------------
People rest at end range, so an angle's clean distribution can be a uniform plus
concentrations at the endpoints. The dwell model adds point masses of weights ``wL, wU``
at ``L`` and ``U``, seen through the same noise::

    p_dwell(x) = (1 - wL - wU) [Phi((U - x)/sigma) - Phi((L - x)/sigma)] / (U - L)
                 + wL N(x; L, sigma) + wU N(x; U, sigma)

mixed with the outliers as above (``(1 - eps) p_dwell + eps / (B - A)``), computed as the
``logaddexp`` of the log components. ``wL, wU >= 0``, ``wL + wU < 1``, flat prior (a
Dirichlet(1, 1, 1) on ``(wL, wU, 1 - wL - wU)``); the parameters become
``(L, U, log sigma, wL, wU)``. ``wL = wU = 0`` is the plain model, and ``dwell=False``
fits exactly that (three parameters).

It is **off by default**, for measured reasons: (1) on a plain noisy uniform the point
mass and the edge of the uniform trade off (a mass ``w ~ sigma / (U - L)`` just inside
``L`` looks like the last sigma of the uniform), so ``L``'s interval doubles to ~2 deg and
its median moves inward by up to ~2 sigma; (2) takes whose end-range excess is spread
over a few degrees (romkit.synth's "sweep" and "dwell" styles: arcsine sweeps, tanh rests)
are not a point mass either: there the dwell model puts ``L, U`` 1-4 deg *inside* the truth
with ``sigma`` 1.2-2.8x too large, no better than the plain model's ~2 deg outside. (The
sample takes use the "reflect" style, uniform up to the limits: the plain model fits them.)
Use it when the data do rest *at* the limits (weights of ~0.1 and more): then the plain
model is biased outward and the dwell model recovers ``L, U, sigma`` and the weights.

Everything is computed in log space. ``log(Phi(b) - Phi(a))`` is `log_gauss_mass`: the
pair is reflected to ``(-b, -a)`` when ``a + b > 0`` so that the larger CDF is never
close to 1 with the smaller one also close to 1, then ``log_ndtr(b) + log1mexp(log_ndtr(a)
- log_ndtr(b))``; it stays finite for samples hundreds of sigmas outside the interval.

The parameters are ``(L, U, log sigma)``. Priors (``prior=``):

* ``"flat"`` (default): uniform on ``A <= L < U <= B``, log-uniform on ``sigma`` in
  ``sigma_bounds`` (default 1e-4 to 0.1 rad: measurement noise of a joint angle, a
  fraction of a degree to ~6 deg; it is not meant to absorb the spread of the motion).
* ``"clinical"``: as ``"flat"`` times independent normals ``L ~ N(l_ref, s)``,
  ``U ~ N(u_ref, s)`` centred on clinical reference values (JARM 1995 by default in
  `estimate_limits`), with ``s = prior_scale`` (default 30 deg): a weak prior; with a
  few thousand frames the data decide. Note that a take's observed range is usually
  narrower than the clinical range, so this prior pulls (slightly) outward.

The posterior (`romkit.rom.limits_posterior`) and the sampler
(`romkit.rom.limits_sampler`, `EndpointEstimator`) build on it; `romkit.rom.limits`
holds the result (`LearntLimits`) and `estimate_limits`.
"""

from __future__ import annotations

import numpy as np
from scipy.special import log_ndtr

__all__ = [
    "BIN_FRACTION",
    "DEFAULT_SIGMA_BOUNDS",
    "bin_samples",
    "endpoint_log_likelihood",
    "endpoint_log_pdf",
    "log_gauss_mass",
]

_PI = np.pi

#: Bounds of one angle of unknown name: the union of the arm angles' domains.
_FALLBACK_BOUNDS = (-_PI, 3 * _PI / 2)
#: Range of the noise standard deviation in radians (log-uniform prior).
DEFAULT_SIGMA_BOUNDS = (1e-4, 0.1)
#: Bin width of the likelihood's statistics, as a fraction of sigma (see `bin_samples`).
BIN_FRACTION = 0.05
#: Samples deeper than this many sigmas inside both endpoints have mass 1 in double.
_DEEP = 8.3
_LOG2 = np.log(2.0)
_LOG_2PI = np.log(2.0 * np.pi)
_SQRT_2PI = np.sqrt(2.0 * np.pi)
#: With dwell, a sample is "deep" once the endpoints' Gaussians add less than this
#: (relative) to the plateau density; ~ the rounding of the uniform mass at `_DEEP`.
_DEEP_TOL = 1e-16


# --------------------------------------------------------------------------------------
# Likelihood
# --------------------------------------------------------------------------------------


def _log1mexp(d: np.ndarray) -> np.ndarray:
    """``log(1 - exp(d))`` for ``d <= 0``, accurate on both sides of ``-log 2``."""
    d = np.minimum(d, 0.0)
    out = np.empty_like(d)
    near = d > -_LOG2
    out[near] = np.log(-np.expm1(d[near]))
    out[~near] = np.log1p(-np.exp(d[~near]))
    return out


def log_gauss_mass(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``log(Phi(b) - Phi(a))`` for ``a <= b``, stable in both tails.

    Parameters
    ----------
    a, b : array-like
        Standardised lower and upper ends, broadcast together, ``a <= b``.

    Returns
    -------
    ndarray
        The log of the standard normal mass between `a` and `b`; ``-inf`` where
        ``a == b``.

    Notes
    -----
    Where ``a + b > 0`` the pair is reflected to ``(-b, -a)`` (same mass), so the upper
    end's CDF is at most ``Phi(|a|)`` and the subtraction never cancels two values near 1.
    Then ``log_ndtr(b) + log1p(-exp(log_ndtr(a) - log_ndtr(b)))``.
    """
    a, b = np.broadcast_arrays(np.asarray(a, dtype=float), np.asarray(b, dtype=float))
    flip = (a + b) > 0
    lo = np.where(flip, -b, a)
    hi = np.where(flip, -a, b)
    lb = log_ndtr(hi)
    with np.errstate(invalid="ignore", divide="ignore"):
        return lb + _log1mexp(log_ndtr(lo) - lb)


def endpoint_log_pdf(
    x: np.ndarray,
    lower: np.ndarray | float,
    upper: np.ndarray | float,
    sigma: np.ndarray | float,
    outlier_fraction: float = 0.0,
    physical_bounds: tuple[float, float] = _FALLBACK_BOUNDS,
    dwell_lower: np.ndarray | float = 0.0,
    dwell_upper: np.ndarray | float = 0.0,
) -> np.ndarray:
    """Per-sample log density of the noisy-uniform model with end-range dwell and outliers.

    Parameters
    ----------
    x : array-like
        Samples (radians).
    lower, upper, sigma : array-like
        Endpoints ``L < U`` and noise ``sigma > 0``; broadcast against `x`.
    outlier_fraction : float, default 0
        Weight ``eps`` of the uniform outlier component, in ``[0, 1)``.
    physical_bounds : (float, float)
        ``(A, B)``: the outlier density is ``1 / (B - A)``.
    dwell_lower, dwell_upper : array-like, default 0
        Dwell weights ``wL, wU >= 0``, ``wL + wU <= 1``, of the point masses at ``L`` and
        ``U`` (seen through the noise: ``N(x; L, sigma)``, ``N(x; U, sigma)``); broadcast
        against `x`. Both 0 (the default) give the plain noisy uniform, exactly.

    Returns
    -------
    ndarray
        ``log p(x | L, U, sigma, wL, wU)``, broadcast shape.
    """
    x = np.asarray(x, dtype=float)
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    sigma = np.asarray(sigma, dtype=float)
    a = (lower - x) / sigma
    b = (upper - x) / sigma
    main = log_gauss_mass(a, b) - np.log(upper - lower)
    wl = np.asarray(dwell_lower, dtype=float)
    wu = np.asarray(dwell_upper, dtype=float)
    if np.any(wl != 0.0) or np.any(wu != 0.0):
        with np.errstate(divide="ignore"):
            log_norm = np.log(sigma) + 0.5 * _LOG_2PI
            main = np.logaddexp(
                np.logaddexp(np.log1p(-(wl + wu)) + main, np.log(wl) - 0.5 * a * a - log_norm),
                np.log(wu) - 0.5 * b * b - log_norm,
            )
    eps = float(outlier_fraction)
    if eps <= 0.0:
        return main
    width = float(physical_bounds[1]) - float(physical_bounds[0])
    return np.logaddexp(np.log1p(-eps) + main, np.log(eps) - np.log(width))


def endpoint_log_likelihood(
    x: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    sigma: np.ndarray,
    outlier_fraction: float = 0.0,
    physical_bounds: tuple[float, float] = _FALLBACK_BOUNDS,
    dwell_lower: np.ndarray | float = 0.0,
    dwell_upper: np.ndarray | float = 0.0,
) -> np.ndarray:
    """Total log-likelihood of the samples for each parameter set (direct, no shortcut).

    Parameters
    ----------
    x : array-like, shape (n,)
        Samples.
    lower, upper, sigma, dwell_lower, dwell_upper : array-like, shape (m,) or scalars
        One parameter set per entry.
    outlier_fraction, physical_bounds
        As in `endpoint_log_pdf`.

    Returns
    -------
    ndarray, shape (m,) (or scalar)
    """
    x = np.asarray(x, dtype=float).reshape(-1)
    lo, hi, s, wl, wu = np.broadcast_arrays(
        np.asarray(lower, dtype=float),
        np.asarray(upper, dtype=float),
        np.asarray(sigma, dtype=float),
        np.asarray(dwell_lower, dtype=float),
        np.asarray(dwell_upper, dtype=float),
    )
    lp = endpoint_log_pdf(
        x,
        lo[..., None],
        hi[..., None],
        s[..., None],
        outlier_fraction,
        physical_bounds,
        wl[..., None],
        wu[..., None],
    )
    return lp.sum(axis=-1)


def bin_samples(x: np.ndarray, width: float) -> tuple[np.ndarray, np.ndarray]:
    """Sufficient statistics of samples for the endpoint likelihood: fine-bin means and counts.

    Parameters
    ----------
    x : array-like, shape (n,)
        Samples, sorted increasingly (finite).
    width : float
        Bin width (radians); bins start at ``x[0]``.

    Returns
    -------
    values : ndarray, shape (m,)
        Mean of the samples in each non-empty bin, increasing.
    counts : ndarray, shape (m,)
        Number of samples in each bin (float).

    Notes
    -----
    ``sum_b counts_b f(values_b)`` equals ``sum_i f(x_i)`` up to the second-order term
    ``sum_b f''(values_b) S_b / 2``, ``S_b`` the within-bin sum of squared deviations
    (at most ``counts_b width**2 / 4``): for the endpoint log density, ``|f''| <~ 1 /
    sigma**2``, so a bin width of ``sigma / 20`` changes the log-likelihood by at most
    ~3e-4 per sample near the endpoints and not at all deep inside (where ``f`` is
    constant). See `EndpointEstimator` for the width used.
    """
    x = np.asarray(x, dtype=float).reshape(-1)
    if x.size == 0:
        return x.copy(), np.zeros(0)
    if not width > 0:
        raise ValueError(f"Expected `width` > 0, got {width}")
    k = np.floor((x - x[0]) / width).astype(np.int64)
    starts = np.flatnonzero(np.r_[True, k[1:] != k[:-1]])
    counts = np.diff(np.r_[starts, x.size]).astype(float)
    return np.add.reduceat(x, starts) / counts, counts
