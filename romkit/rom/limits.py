"""Learnt joint limits: the endpoints of each arm angle's observed range, sampled with emcee.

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

Sampling and speed
------------------
Walkers start in a small ball (a tenth of ``max(sigma, (U - L) / n)`` wide) around the
maximum of the posterior, which is close to the data min/max, found by a
Nelder-Mead search started from the best of a few trimmed data min/max pairs (the raw
min/max themselves when there are no outliers). `emcee.EnsembleSampler` runs with
``vectorize=True``: the log-posterior takes all walkers at once, shape
``(n_walkers, 3)``. The data are sorted once; a sample more than ``8.3 sigma`` inside
both endpoints has ``Phi(b) - Phi(a) = 1`` to double precision, so the samples that
are that deep inside for *every* walker contribute a constant per walker and are
counted, not evaluated. When a walker's interval is wider than ``2 * 8.3`` sigmas, a
sample's mass is ``Phi(min(b, -a))`` to a relative error below ``2 Q(8.3) ~ 1e-16``
(the normal tail is log-concave), one CDF call instead of two; with ``eps > 0`` the
outlier floor keeps ``p`` away from 0, so ``log(c1 ndtr(m) + c2)`` cannot underflow.
Narrower intervals take the general `log_gauss_mass` path. All of this is exact to
rounding and cuts the work to the samples near the endpoints. The moves are
differential evolution (`emcee.moves.DEMove`, 90%) with some stretch moves (10%):
their autocorrelation times here are about a third of the stretch move's alone.
For very long fits ``max_samples`` fits a seeded random subset of
that size instead (wider, honest intervals; off by default).

After ``n_burn`` steps are discarded, ``n_steps`` steps are kept. The integrated
autocorrelation time ``tau`` of each parameter is estimated with
``get_autocorr_time(tol=0)``; the chain is *converged* when ``n_steps >= 50 * max(tau)``,
otherwise a `ConvergenceWarning` is issued. Reported values are posterior medians and
equal-tailed 95% intervals (2.5 and 97.5 percentiles).
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass

import numpy as np
from scipy.special import expit, log_ndtr, logit, ndtr

from romkit.arm.angles import ARM_DOF_NAMES
from romkit.errors import RomkitWarning
from romkit.rom.reference import JointLimits, jarm_1995_limits

__all__ = [
    "AUTOCORR_FACTOR",
    "BIN_FRACTION",
    "DEFAULT_PHYSICAL_BOUNDS",
    "DEFAULT_SIGMA_BOUNDS",
    "ConvergenceWarning",
    "EndpointEstimator",
    "LearntLimits",
    "bin_samples",
    "endpoint_log_likelihood",
    "endpoint_log_pdf",
    "estimate_limits",
    "log_gauss_mass",
]

_PI = np.pi

#: Physical bounds ``(A, B)`` of v0..v6 in radians: the domains of the angle
#: representation (`romkit.arm.angles`), closed.
DEFAULT_PHYSICAL_BOUNDS: dict[str, tuple[float, float]] = {
    "shoulder_flexion": (-_PI / 2, 3 * _PI / 2),
    "shoulder_abduction": (-_PI / 2, 3 * _PI / 2),
    "shoulder_internal_rotation": (-_PI / 2, _PI / 2),
    "elbow_flexion": (-_PI, _PI),
    "forearm_pronation": (-_PI, _PI),
    "wrist_palmar_flexion": (-_PI, _PI),
    "wrist_radial_deviation": (-_PI / 2, _PI / 2),
}
#: Bounds of one angle of unknown name: the union of the arm angles' domains.
_FALLBACK_BOUNDS = (-_PI, 3 * _PI / 2)
#: Range of the noise standard deviation in radians (log-uniform prior).
DEFAULT_SIGMA_BOUNDS = (1e-4, 0.1)
#: A chain is converged when it is at least this many autocorrelation times long.
AUTOCORR_FACTOR = 50.0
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


class ConvergenceWarning(RomkitWarning):
    """An MCMC chain is shorter than `AUTOCORR_FACTOR` autocorrelation times."""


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


class _LogPosterior:
    """Vectorised log-posterior of ``theta = (L, U, log sigma[, wL, wU])``, shape ``(m, k)``.

    ``k = 5`` with ``dwell=True`` (dwell weights ``wL, wU`` in columns 3 and 4), else 3.
    The data are sorted values ``x`` with sample counts ``counts`` (the likelihood is
    ``sum_b counts_b log p(x_b)``): raw samples (counts 1) or `bin_sorted` statistics.
    """

    def __init__(
        self,
        x_sorted: np.ndarray,
        outlier_fraction: float,
        physical_bounds: tuple[float, float],
        sigma_bounds: tuple[float, float],
        prior_centre: tuple[float, float] | None,
        prior_scale: float,
        dwell: bool = False,
        counts: np.ndarray | None = None,
    ) -> None:
        self.x = x_sorted
        # Sample counts of the values (bin means, see `bin_sorted`); ones for raw samples.
        self.w = np.ones(x_sorted.size) if counts is None else np.asarray(counts, dtype=float)
        self.cw = np.r_[0.0, np.cumsum(self.w)]
        self.eps = float(outlier_fraction)
        self.bounds = (float(physical_bounds[0]), float(physical_bounds[1]))
        self.log_sigma_bounds = (np.log(sigma_bounds[0]), np.log(sigma_bounds[1]))
        self.centre = prior_centre
        self.scale = float(prior_scale)
        self.log_width = np.log(self.bounds[1] - self.bounds[0])
        self.dwell = bool(dwell)
        self.ndim = 5 if self.dwell else 3

    def _log_pdf(self, x, lo, hi, s, wl=0.0, wu=0.0):
        return endpoint_log_pdf(x, lo, hi, s, self.eps, self.bounds, wl, wu)

    def log_prior(self, theta: np.ndarray) -> np.ndarray:
        lo, hi, ls = theta[:, 0], theta[:, 1], theta[:, 2]
        a, b = self.bounds
        ok = (a <= lo) & (lo < hi) & (hi <= b)
        ok &= (self.log_sigma_bounds[0] <= ls) & (ls <= self.log_sigma_bounds[1])
        if self.dwell:
            # Flat (Dirichlet(1, 1, 1)) on the weights (wL, wU, 1 - wL - wU).
            wl, wu = theta[:, 3], theta[:, 4]
            ok &= (wl >= 0) & (wu >= 0) & (wl + wu < 1)
        out = np.where(ok, 0.0, -np.inf)
        if self.centre is not None:
            zl = (lo - self.centre[0]) / self.scale
            zu = (hi - self.centre[1]) / self.scale
            out = out - 0.5 * (zl * zl + zu * zu)
        return out

    @staticmethod
    def _depth(lo, hi, s, wl, wu) -> np.ndarray:
        """Per row, the depth (in sigmas) beyond which a sample's density is the plateau's.

        At least `_DEEP` (uniform mass 1); with dwell also deep enough that the point
        masses' Gaussians add less than `_DEEP_TOL` relative to the plateau
        ``(1 - wL - wU) / (U - L)``: ``max(wL, wU) phi(D) / sigma <= tol * plateau``.
        """
        w0 = 1.0 - wl - wu
        wmax = np.maximum(wl, wu)
        with np.errstate(divide="ignore", invalid="ignore"):
            d2 = 2.0 * (
                np.log(wmax) - np.log(w0) + np.log((hi - lo) / s) - 0.5 * _LOG_2PI
            ) - 2.0 * np.log(_DEEP_TOL)
            d = np.sqrt(np.maximum(d2, 0.0))
        d = np.where(wmax > 0, np.where(w0 > 0, d, np.inf), 0.0)
        return np.maximum(d, _DEEP)

    def _edge(self, i0: int, i1: int) -> tuple[np.ndarray, np.ndarray, float]:
        """Values outside ``[i0, i1)``, their counts, and the total count inside."""
        if i1 > i0:
            w = self.w
            edge = np.concatenate([self.x[:i0], self.x[i1:]])
            return edge, np.concatenate([w[:i0], w[i1:]]), float(self.cw[i1] - self.cw[i0])
        return self.x, self.w, 0.0

    def log_likelihood(self, theta: np.ndarray) -> np.ndarray:
        """Exact log-likelihood of valid rows (``L < U``, finite ``sigma``)."""
        if self.dwell:
            return self._log_likelihood_dwell(theta)
        x = self.x
        lo, hi, s = theta[:, 0], theta[:, 1], np.exp(theta[:, 2])
        # Samples deep inside [L, U] for every row: their mass is 1 to double precision.
        i0 = int(np.searchsorted(x, np.max(lo + _DEEP * s), side="right"))
        i1 = int(np.searchsorted(x, np.min(hi - _DEEP * s), side="left"))
        edge, we, n_deep = self._edge(i0, i1)
        ll = np.empty(lo.size)
        # Intervals wider than 2 * _DEEP sigmas: log(Phi(b) - Phi(a)) = log_ndtr(min(b, -a))
        # to a relative error below 2 Q(_DEEP) (log-concavity of the normal tail), one call.
        wide = (hi - lo) > 2 * _DEEP * s
        if np.any(wide):
            lw, hw, sw = lo[wide, None], hi[wide, None], s[wide, None]
            m = np.minimum(hw - edge, edge - lw) / sw
            if self.eps > 0:
                # The outlier floor keeps p > 0: no underflow, so p itself is accurate.
                c1 = (1.0 - self.eps) / (hw - lw)
                c2 = self.eps * np.exp(-self.log_width)
                ll[wide] = np.log(c1 * ndtr(m) + c2) @ we
            else:
                ll[wide] = (log_ndtr(m) - np.log(hw - lw)) @ we
        if not np.all(wide):
            nw = ~wide
            ln, hn, sn = lo[nw, None], hi[nw, None], s[nw, None]
            if self.eps > 0:
                # Reflected so that a + b <= 0: no cancellation of two CDFs near 1; the
                # outlier floor makes the absolute error of the difference harmless.
                a, b = (ln - edge) / sn, (hn - edge) / sn
                flip = (a + b) > 0
                mass = np.where(flip, ndtr(-a) - ndtr(-b), ndtr(b) - ndtr(a))
                c1 = (1.0 - self.eps) / (hn - ln)
                c2 = self.eps * np.exp(-self.log_width)
                ll[nw] = np.log(c1 * np.maximum(mass, 0.0) + c2) @ we
            else:
                ll[nw] = self._log_pdf(edge[None, :], ln, hn, sn) @ we
        if n_deep:
            deep = -np.log(hi - lo)
            if self.eps > 0:
                deep = np.logaddexp(np.log1p(-self.eps) + deep, np.log(self.eps) - self.log_width)
            ll = ll + n_deep * deep
        return ll

    def _log_likelihood_dwell(self, theta: np.ndarray) -> np.ndarray:
        """`log_likelihood` with the end-range point masses (same shortcuts, deeper cut)."""
        x = self.x
        lo, hi, s = theta[:, 0], theta[:, 1], np.exp(theta[:, 2])
        wl, wu = theta[:, 3], theta[:, 4]
        w0 = 1.0 - wl - wu
        depth = self._depth(lo, hi, s, wl, wu)
        # Samples deeper than `depth` inside [L, U] for every row: density = the plateau.
        i0 = int(np.searchsorted(x, np.max(lo + depth * s), side="right"))
        i1 = int(np.searchsorted(x, np.min(hi - depth * s), side="left"))
        edge, we, n_deep = self._edge(i0, i1)
        ll = np.empty(lo.size)
        eps = self.eps
        c2 = eps * np.exp(-self.log_width)
        # Intervals wider than 2 * depth sigmas: one CDF call for the plateau (as in the
        # plain model) and only the nearer endpoint's Gaussian (the other one is more than
        # `depth` sigmas away, below `_DEEP_TOL` of the plateau there).
        wide = (hi - lo) > 2 * depth * s
        if np.any(wide):
            lw, hw, sw = lo[wide, None], hi[wide, None], s[wide, None]
            dl, du = edge - lw, hw - edge
            m = np.minimum(du, dl) / sw
            wnear = np.where(dl <= du, wl[wide, None], wu[wide, None])
            cp = w0[wide, None] / (hw - lw)
            cg = wnear / (sw * _SQRT_2PI)
            if eps > 0:
                # All terms positive and p >= c2 > 0: the linear sum is accurate.
                p = cp * ndtr(m) + cg * np.exp(-0.5 * m * m)
                ll[wide] = np.log((1.0 - eps) * p + c2) @ we
            else:
                with np.errstate(divide="ignore"):
                    lp = np.logaddexp(np.log(cp) + log_ndtr(m), np.log(cg) - 0.5 * m * m)
                ll[wide] = lp @ we
        if not np.all(wide):
            nw = ~wide
            ln, hn, sn = lo[nw, None], hi[nw, None], s[nw, None]
            wln, wun = wl[nw, None], wu[nw, None]
            if eps > 0:
                a, b = (ln - edge) / sn, (hn - edge) / sn
                flip = (a + b) > 0
                mass = np.where(flip, ndtr(-a) - ndtr(-b), ndtr(b) - ndtr(a))
                p = w0[nw, None] * np.maximum(mass, 0.0) / (hn - ln)
                p += (wln * np.exp(-0.5 * a * a) + wun * np.exp(-0.5 * b * b)) / (sn * _SQRT_2PI)
                ll[nw] = np.log((1.0 - eps) * p + c2) @ we
            else:
                ll[nw] = self._log_pdf(edge[None, :], ln, hn, sn, wln, wun) @ we
        if n_deep:
            with np.errstate(divide="ignore"):
                deep = np.log(w0) - np.log(hi - lo)
            if eps > 0:
                deep = np.logaddexp(np.log1p(-eps) + deep, np.log(eps) - self.log_width)
            ll = ll + n_deep * deep
        return ll

    def __call__(self, theta: np.ndarray) -> np.ndarray:
        theta = np.atleast_2d(np.asarray(theta, dtype=float))
        lp = self.log_prior(theta)
        ok = np.isfinite(lp)
        if np.any(ok):
            ll = self.log_likelihood(theta[ok])
            lp[ok] = lp[ok] + ll
            lp[ok] = np.where(np.isnan(lp[ok]), -np.inf, lp[ok])
        return lp


class _Unbounded:
    """The log-posterior in the sampler's coordinates: ``log sigma`` as a logit.

    ``u = logit((log sigma - a) / (b - a))`` for the prior's bounds ``[a, b]`` of ``log
    sigma``, with the log-Jacobian ``log((b - a) s (1 - s))``, ``s = expit(u)``, added: the
    same posterior, with no wall where ``sigma`` piles up at a bound (real takes often put
    it at its upper bound), which halves the autocorrelation times.
    """

    def __init__(self, post: _LogPosterior) -> None:
        self.post = post
        self.a, b = post.log_sigma_bounds
        self.span = b - self.a

    def log_jacobian(self, u: np.ndarray) -> np.ndarray:
        z = u[:, 2]
        return np.log(self.span) - np.logaddexp(0.0, z) - np.logaddexp(0.0, -z)

    def to_theta(self, u: np.ndarray) -> np.ndarray:
        theta = np.array(u, dtype=float, ndmin=2)
        theta[:, 2] = self.a + self.span * expit(theta[:, 2])
        return theta

    def from_theta(self, theta: np.ndarray) -> np.ndarray:
        u = np.array(theta, dtype=float, ndmin=2)
        u[:, 2] = logit(np.clip((u[:, 2] - self.a) / self.span, 1e-9, 1.0 - 1e-9))
        return u

    def __call__(self, u: np.ndarray) -> np.ndarray:
        u = np.atleast_2d(np.asarray(u, dtype=float))
        return self.post(self.to_theta(u)) + self.log_jacobian(u)


# --------------------------------------------------------------------------------------
# Estimator
# --------------------------------------------------------------------------------------


def _as_rng(random_state) -> np.random.Generator:
    if isinstance(random_state, np.random.RandomState):
        return np.random.default_rng(random_state.randint(0, 2**31 - 1))
    return np.random.default_rng(random_state)


class EndpointEstimator:
    """Bayesian endpoints ``[L, U]`` and noise ``sigma`` of one angle's observed range.

    Parameters
    ----------
    n_walkers : int, default 32
        Number of emcee walkers (at least twice the number of parameters: 10 with
        dwell, 6 without).
    n_steps : int, default 600
        Steps kept after burn-in. Convergence needs ``n_steps >= 50 * tau``; with the
        differential-evolution moves used (and ``sigma`` sampled as a logit), ``tau`` is
        about 10-18 steps: a chain shorter than that is extended (`max_steps`).
    n_burn : int, default 100
        Burn-in steps, discarded.
    max_steps : int, optional
        A chain still shorter than ``50 * tau`` after `n_steps` is extended (to about
        ``55 * tau``) up to this many kept steps; default ``3 * n_steps``.
    dwell : bool, default False
        Model end-range dwell: point masses of weights ``wL, wU`` at the endpoints (see
        the module docstring, also for why it is off by default). Data that rest at the
        limits put the plain model's endpoints about two sigmas too far out with too
        small a ``sigma``; the dwell model corrects that when the rests are at the limits.
        ``False`` fits the plain noisy uniform, exactly the model of earlier versions.
    outlier_fraction : float, default 1e-3
        Fixed weight ``eps`` of the uniform outlier component over the physical bounds
        (marker swaps); 0 switches it off. A sparse tail of the motion whose density is
        below about ``eps / (B - A)`` is explained as outliers too (see `outlier_share_`).
    prior : {"flat", "clinical"}, default "flat"
        Flat in ``A <= L < U <= B`` (and log-uniform in ``sigma``), or that times weak
        normal priors on ``L`` and ``U`` centred on `prior_limits`.
    prior_limits : (float, float), optional
        Centres ``(l_ref, u_ref)`` in radians of the clinical prior; required with
        ``prior="clinical"``.
    prior_scale : float, default radians(30)
        Standard deviation in radians of the clinical prior.
    physical_bounds : (float, float), optional
        ``(A, B)`` in radians; defaults to ``(-pi, 3 pi / 2)``, the union of the arm
        angles' domains (`estimate_limits` passes each angle's own domain).
    sigma_bounds : (float, float), default (1e-4, 0.1)
        Range of ``sigma`` in radians.
    max_samples : int, optional
        Fit a random subset of at most this many samples (for 1e5+ frames). Off by
        default: the likelihood is exact and only samples near the endpoints cost.
    thin : int, default 1
        Keep every `thin`-th step in `chain_`.
    random_state : None, int or numpy Generator
        Seeds the walker initialisation, the subset and the sampler.

    Attributes
    ----------
    lower_, upper_, sigma_ : float
        Posterior medians (radians).
    lower_interval_, upper_interval_, sigma_interval_ : ndarray, shape (2,)
        Equal-tailed 95% posterior intervals.
    dwell_lower_, dwell_upper_ : float
        Posterior medians of the dwell weights ``wL, wU`` (0 with ``dwell=False``).
    dwell_lower_interval_, dwell_upper_interval_ : ndarray, shape (2,)
        Their equal-tailed 95% intervals (``[0, 0]`` with ``dwell=False``).
    chain_ : ndarray, shape (n_draws, k)
        Flat posterior draws, columns ``(lower, upper, sigma, dwell_lower, dwell_upper)``
        (``k = 5``), or the first three with ``dwell=False``.
    log_prob_ : ndarray, shape (n_draws,)
        Log-posterior of each draw.
    autocorr_time_ : ndarray, shape (k,)
        Integrated autocorrelation times in steps of the sampled ``(L, U, logit of log
        sigma[, wL, wU])`` (see `_Unbounded`).
    n_steps_ : int
        Steps kept (`n_steps`, or more when the chain was extended).
    converged_ : bool
        ``n_steps_ >= 50 * max(autocorr_time_)``.
    acceptance_fraction_ : float
        Mean acceptance fraction of the walkers.
    map_ : ndarray, shape (k,)
        The posterior maximum ``(lower, upper, sigma[, wL, wU])`` the walkers started
        from.
    outlier_share_ : float
        Fraction of the samples that the median parameters explain as outliers rather
        than as motion: large values (> ``outlier_fraction``) mean the motion is far
        from uniform near an endpoint and the box cuts a sparse tail.
    sigma_at_bound_ : bool
        The 97.5% point of ``sigma`` is within 5% of its upper bound: the data are not
        a noisy uniform (e.g. peaked), read the endpoints with care.
    raw_min_, raw_max_ : float
        Minimum and maximum of the data.
    n_samples_ : int
        Number of samples used in the fit.

    Examples
    --------
    >>> est = EndpointEstimator(random_state=0).fit(x)  # doctest: +SKIP
    >>> est.lower_, est.upper_interval_                  # doctest: +SKIP
    """

    def __init__(
        self,
        n_walkers: int = 32,
        n_steps: int = 600,
        n_burn: int = 100,
        max_steps: int | None = None,
        dwell: bool = False,
        outlier_fraction: float = 1e-3,
        prior: str = "flat",
        prior_limits: tuple[float, float] | None = None,
        prior_scale: float = float(np.radians(30.0)),
        physical_bounds: tuple[float, float] | None = None,
        sigma_bounds: tuple[float, float] = DEFAULT_SIGMA_BOUNDS,
        max_samples: int | None = None,
        thin: int = 1,
        random_state=None,
    ) -> None:
        self.n_walkers = n_walkers
        self.n_steps = n_steps
        self.n_burn = n_burn
        self.max_steps = max_steps
        self.dwell = dwell
        self.outlier_fraction = outlier_fraction
        self.prior = prior
        self.prior_limits = prior_limits
        self.prior_scale = prior_scale
        self.physical_bounds = physical_bounds
        self.sigma_bounds = sigma_bounds
        self.max_samples = max_samples
        self.thin = thin
        self.random_state = random_state

    # ---- checks ------------------------------------------------------------------
    def _check_params(self) -> tuple[tuple[float, float], tuple[float, float] | None]:
        if not isinstance(self.dwell, (bool, np.bool_)):
            raise ValueError(f"Expected dwell True or False, got {self.dwell!r}")
        n_min = 10 if self.dwell else 6
        if int(self.n_walkers) < n_min:
            raise ValueError(f"Expected n_walkers >= {n_min}, got {self.n_walkers}")
        if int(self.n_steps) < 1 or int(self.n_burn) < 0:
            raise ValueError(
                f"Expected n_steps >= 1 and n_burn >= 0, got {self.n_steps}, {self.n_burn}"
            )
        if not 0.0 <= float(self.outlier_fraction) < 1.0:
            raise ValueError(f"Expected 0 <= outlier_fraction < 1, got {self.outlier_fraction}")
        bounds = _FALLBACK_BOUNDS if self.physical_bounds is None else self.physical_bounds
        bounds = (float(bounds[0]), float(bounds[1]))
        if not bounds[0] < bounds[1]:
            raise ValueError(f"Expected physical_bounds (A, B) with A < B, got {bounds}")
        s0, s1 = self.sigma_bounds
        if not 0.0 < s0 < s1:
            raise ValueError(f"Expected sigma_bounds (s0, s1) with 0 < s0 < s1, got {(s0, s1)}")
        if self.prior == "flat":
            centre = None
        elif self.prior == "clinical":
            if self.prior_limits is None:
                raise ValueError('prior="clinical" needs prior_limits=(lower, upper) in radians')
            centre = (float(self.prior_limits[0]), float(self.prior_limits[1]))
            if not float(self.prior_scale) > 0:
                raise ValueError(f"Expected prior_scale > 0, got {self.prior_scale}")
        else:
            raise ValueError(f'Expected prior "flat" or "clinical", got {self.prior!r}')
        return bounds, centre

    # ---- initialisation ------------------------------------------------------------
    @staticmethod
    def _start(post: _LogPosterior, x: np.ndarray) -> np.ndarray:
        """Posterior maximum from the best trimmed min/max pair, as ``(L, U, log s[, w])``."""
        n = x.size
        a, b = post.bounds
        ls0, ls1 = post.log_sigma_bounds
        span = max(x[-1] - x[0], 1e-3)
        starts: list[tuple[float, float, float]] = []
        for k in sorted({0, 1, 3, int(0.003 * n), int(0.01 * n), int(0.03 * n)}):
            k = min(k, (n - 1) // 2)
            lo, hi = x[k], x[n - 1 - k]
            if hi - lo < 1e-9:
                lo, hi = lo - 1e-3, hi + 1e-3
            for frac in (1e-3, 1e-2, 3e-2, 1e-1):
                starts.append((lo, hi, np.log(frac * max(hi - lo, 1e-3))))
        cands = np.array(starts)
        cands[:, 0] = np.clip(cands[:, 0], a, b)
        cands[:, 1] = np.clip(cands[:, 1], a, b)
        cands[:, 2] = np.clip(cands[:, 2], ls0, ls1)
        if post.dwell:
            ws = np.array([0.0, 0.02, 0.1, 0.25])
            cands = np.vstack([np.column_stack([cands, np.full((len(cands), 2), w)]) for w in ws])
        lp = post(cands)
        best = cands[int(np.argmax(lp))]

        if post.dwell:
            # Nelder-Mead on unconstrained weights: w = softmax(0, zL, zU)[1:], floored at
            # a tiny value so that a zero weight has a finite preimage.
            def to_theta(t):
                z = np.array([0.0, t[3], t[4]])
                w = np.exp(z - z.max())
                w /= w.sum()
                return np.r_[t[:3], w[1], w[2]]

            w = np.maximum(best[3:], 1e-4)
            best = np.r_[best[:3], np.log(w / (1.0 - w.sum()))]
        else:

            def to_theta(t):
                return t

        def nll(t):
            v = post(to_theta(t)[None, :])[0]
            return -v if np.isfinite(v) else 1e300

        scale = np.r_[0.02 * span, 0.02 * span, 0.3, [1.0] * (post.ndim - 3)]
        simplex = np.vstack([best, best + np.diag(scale)])
        from scipy.optimize import minimize  # fitting only: loading a model needs neither

        res = minimize(
            nll,
            best,
            method="Nelder-Mead",
            options={
                "initial_simplex": simplex,
                "xatol": 1e-6,
                "fatol": 1e-4,
                "maxiter": 1000 * post.ndim,
            },
        )
        t = res.x if np.isfinite(nll(res.x)) and nll(res.x) < 1e300 else best
        return to_theta(t)

    # ---- fit -----------------------------------------------------------------------
    def fit(self, x: np.ndarray, y=None) -> EndpointEstimator:
        """Sample the posterior of ``(L, U, sigma)`` given the samples of one angle.

        Parameters
        ----------
        x : array-like, shape (n,)
            Angle samples in radians; non-finite values are dropped.
        y : None
            Ignored (scikit-learn convention).

        Returns
        -------
        self

        Raises
        ------
        ValueError
            With fewer than 2 finite samples, or bad parameters.

        Warns
        -----
        ConvergenceWarning
            When ``n_steps_ < 50 * max(autocorr_time_)`` (after extending to `max_steps`).
        """
        bounds, centre = self._check_params()
        x = np.asarray(x, dtype=float).reshape(-1)
        x = x[np.isfinite(x)]
        if x.size < 2:
            raise ValueError(f"Expected at least 2 finite samples, got {x.size}")
        rng = _as_rng(self.random_state)
        if self.max_samples is not None and x.size > int(self.max_samples):
            x = rng.choice(x, size=int(self.max_samples), replace=False)
        x = np.sort(x)
        self.raw_min_, self.raw_max_ = float(x[0]), float(x[-1])
        self.n_samples_ = int(x.size)

        dwell = bool(self.dwell)

        def posterior(width: float) -> _LogPosterior:
            values, counts = bin_samples(x, width)
            return _LogPosterior(
                values, self.outlier_fraction, bounds, self.sigma_bounds, centre,
                self.prior_scale, dwell, counts,
            )  # fmt: skip

        # The start on bins fine for every sigma the prior allows (or a 1e-5 of the
        # range, for huge takes), the sampling on bins fine for the sigmas near it.
        s_min = float(self.sigma_bounds[0])
        width0 = max(BIN_FRACTION * s_min, 1e-5 * (x[-1] - x[0]))
        t0 = self._start(posterior(width0), x)
        self.bin_width_ = max(BIN_FRACTION * max(float(np.exp(t0[2])), s_min), width0)
        post = posterior(self.bin_width_)
        self.n_bins_ = int(post.x.size)
        nd = post.ndim
        nw = int(self.n_walkers)
        s0 = np.exp(t0[2])
        # Small ball: a fraction of the posterior width of an endpoint, ~ max(s, range/n),
        # and of a weight, ~ sqrt(w / n).
        width = max(s0, (t0[1] - t0[0]) / x.size)
        spread = np.r_[
            0.1 * width, 0.1 * width, 0.02, 0.1 * np.sqrt((t0[3:] + 1.0 / x.size) / x.size)
        ]

        def ball(scale, k):
            p = t0 + scale * rng.standard_normal((k, nd))
            p[:, 3:] = np.abs(p[:, 3:])  # reflected at w = 0
            return p

        p0 = ball(spread, nw)
        bad = ~np.isfinite(post(p0))
        for _ in range(100):
            if not bad.any():
                break
            p0[bad] = ball(0.1 * spread, int(bad.sum()))
            bad = ~np.isfinite(post(p0))
        p0[bad] = t0

        import emcee

        moves = [(emcee.moves.DEMove(), 0.9), (emcee.moves.StretchMove(), 0.1)]
        target = _Unbounded(post)
        sampler = emcee.EnsembleSampler(nw, nd, target, vectorize=True, moves=moves)
        sampler.random_state = np.random.RandomState(int(rng.integers(2**31 - 1))).get_state()
        state = target.from_theta(p0)
        if int(self.n_burn) > 0:
            state = sampler.run_mcmc(state, int(self.n_burn))
            sampler.reset()
        sampler.run_mcmc(state, int(self.n_steps))
        n_max = 3 * int(self.n_steps) if self.max_steps is None else int(self.max_steps)
        while True:  # extend a chain that is too short, up to `max_steps`
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                tau = np.asarray(sampler.get_autocorr_time(tol=0), dtype=float)
            tmax = float(np.max(tau)) if np.all(np.isfinite(tau)) else np.inf
            n_done = sampler.iteration
            if n_done >= AUTOCORR_FACTOR * tmax or n_done >= n_max:
                break
            want = AUTOCORR_FACTOR * tmax * 1.1 if np.isfinite(tmax) else n_max
            sampler.run_mcmc(None, int(min(n_max, max(want, n_done + 100))) - n_done)
        self.autocorr_time_ = tau
        self.n_steps_ = int(n_done)
        self.converged_ = bool(n_done >= AUTOCORR_FACTOR * tmax)
        self.acceptance_fraction_ = float(np.mean(sampler.acceptance_fraction))

        thin = max(int(self.thin), 1)
        flat_u = sampler.get_chain(flat=True, thin=thin)
        self.log_prob_ = sampler.get_log_prob(flat=True, thin=thin) - target.log_jacobian(flat_u)
        flat = target.to_theta(flat_u)
        flat[:, 2] = np.exp(flat[:, 2])
        self.chain_ = flat
        q = np.percentile(flat, [2.5, 50.0, 97.5], axis=0)
        self.lower_, self.upper_, self.sigma_ = (float(v) for v in q[1, :3])
        self.lower_interval_ = q[[0, 2], 0]
        self.upper_interval_ = q[[0, 2], 1]
        self.sigma_interval_ = q[[0, 2], 2]
        if dwell:
            self.dwell_lower_, self.dwell_upper_ = float(q[1, 3]), float(q[1, 4])
            self.dwell_lower_interval_ = q[[0, 2], 3]
            self.dwell_upper_interval_ = q[[0, 2], 4]
        else:
            self.dwell_lower_ = self.dwell_upper_ = 0.0
            self.dwell_lower_interval_ = np.zeros(2)
            self.dwell_upper_interval_ = np.zeros(2)
        self.map_ = np.r_[t0[0], t0[1], np.exp(t0[2]), t0[3:]]
        eps = float(self.outlier_fraction)
        if eps > 0:
            lp = endpoint_log_pdf(
                x,
                self.lower_,
                self.upper_,
                self.sigma_,
                0.0,
                bounds,
                self.dwell_lower_,
                self.dwell_upper_,
            )
            log_out = np.log(eps) - np.log(bounds[1] - bounds[0])
            self.outlier_share_ = float(np.mean(log_out > np.log1p(-eps) + lp))
        else:
            self.outlier_share_ = 0.0
        self.sigma_at_bound_ = bool(self.sigma_interval_[1] > 0.95 * self.sigma_bounds[1])
        if not self.converged_:
            warnings.warn(
                f"MCMC chain of {self.n_steps_} steps is shorter than "
                f"{AUTOCORR_FACTOR:g} autocorrelation times (max tau = {tmax:.1f} steps); "
                "increase n_steps",
                ConvergenceWarning,
                stacklevel=2,
            )
        return self


# --------------------------------------------------------------------------------------
# All the angles at once
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class LearntLimits:
    """Learnt endpoints of several angles, with their uncertainty.

    Parameters
    ----------
    names : tuple of str, length n
    lower, upper, sigma : ndarray, shape (n,)
        Posterior medians in radians.
    lower_interval, upper_interval, sigma_interval : ndarray, shape (n, 2)
        Equal-tailed 95% intervals in radians.
    n_samples : ndarray of int, shape (n,)
        Samples used per angle.
    autocorr_time : ndarray, shape (n, 3) or (n, 5)
        Autocorrelation times (steps) of ``(L, U, log sigma)``, and ``(wL, wU)`` for
        dwell fits.
    converged : ndarray of bool, shape (n,)
    raw_min, raw_max : ndarray, shape (n,)
        Minimum and maximum of the samples (radians), for comparison.
    outlier_share : ndarray, shape (n,)
        `EndpointEstimator.outlier_share_` per angle.
    source : str
        A description of where the limits come from.
    dwell_lower, dwell_upper : ndarray, shape (n,), optional
        Posterior medians of the end-range dwell weights ``wL, wU``
        (`EndpointEstimator.dwell_lower_`); zeros when omitted (a fit without dwell).
    """

    names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    sigma: np.ndarray
    lower_interval: np.ndarray
    upper_interval: np.ndarray
    sigma_interval: np.ndarray
    n_samples: np.ndarray
    autocorr_time: np.ndarray
    converged: np.ndarray
    raw_min: np.ndarray
    raw_max: np.ndarray
    outlier_share: np.ndarray
    source: str = "learnt (romkit.rom.limits)"
    dwell_lower: np.ndarray | None = None
    dwell_upper: np.ndarray | None = None

    _ARRAYS = (
        "lower",
        "upper",
        "sigma",
        "lower_interval",
        "upper_interval",
        "sigma_interval",
        "n_samples",
        "autocorr_time",
        "converged",
        "raw_min",
        "raw_max",
        "outlier_share",
        "dwell_lower",
        "dwell_upper",
    )
    #: Arrays that `from_state` may do without (states written before dwell): zeros.
    _OPTIONAL = ("dwell_lower", "dwell_upper")

    def __post_init__(self) -> None:
        names = tuple(str(n) for n in self.names)
        n = len(names)
        shapes = {
            "lower": (n,),
            "upper": (n,),
            "sigma": (n,),
            "lower_interval": (n, 2),
            "upper_interval": (n, 2),
            "sigma_interval": (n, 2),
            "n_samples": (n,),
            "autocorr_time": (n, 3),
            "converged": (n,),
            "raw_min": (n,),
            "raw_max": (n,),
            "outlier_share": (n,),
            "dwell_lower": (n,),
            "dwell_upper": (n,),
        }
        dtypes = {"n_samples": np.int64, "converged": bool}
        object.__setattr__(self, "names", names)
        for key, shape in shapes.items():
            value = getattr(self, key)
            if value is None and key in self._OPTIONAL:
                value = np.zeros(n)
            arr = np.array(value, dtype=dtypes.get(key, float))
            if key == "autocorr_time" and arr.shape == (n, 5):
                shape = (n, 5)
            if arr.shape != shape:
                raise ValueError(f"Expected `{key}` to have shape {shape}, got {arr.shape}")
            arr.setflags(write=False)
            object.__setattr__(self, key, arr)

    def as_joint_limits(self, bound: str = "median") -> JointLimits:
        """The learnt box as `JointLimits`, to replace the reference limits.

        Parameters
        ----------
        bound : {"median", "outer", "inner"}, default "median"
            Posterior medians, or the 95% interval ends that give the widest
            (``lower_interval[:, 0]``, ``upper_interval[:, 1]``) or the narrowest box.

        Returns
        -------
        JointLimits
        """
        if bound == "median":
            lo, hi = self.lower, self.upper
        elif bound == "outer":
            lo, hi = self.lower_interval[:, 0], self.upper_interval[:, 1]
        elif bound == "inner":
            lo, hi = self.lower_interval[:, 1], self.upper_interval[:, 0]
        else:
            raise ValueError(f'Expected bound "median", "outer" or "inner", got {bound!r}')
        return JointLimits(lo, hi, self.names, f"{self.source} [{bound}]")

    @property
    def lower_degrees(self) -> np.ndarray:
        """Median lower limits in degrees."""
        return np.degrees(self.lower)

    @property
    def upper_degrees(self) -> np.ndarray:
        """Median upper limits in degrees."""
        return np.degrees(self.upper)

    def to_state(self) -> tuple[dict[str, np.ndarray], dict]:
        """Plain arrays and a JSON-able header, for an ``.npz`` without pickle.

        Returns
        -------
        arrays : dict of str to ndarray
            Numeric arrays (float, int64, bool), keyed by field name.
        meta : dict
            ``{"names": [...], "source": str}``.
        """
        arrays = {k: np.array(getattr(self, k)) for k in self._ARRAYS}
        meta = {"names": list(self.names), "source": self.source}
        json.dumps(meta)
        return arrays, meta

    @classmethod
    def from_state(cls, arrays: Mapping[str, np.ndarray], meta: Mapping) -> LearntLimits:
        """Inverse of `to_state`.

        Parameters
        ----------
        arrays : mapping of str to array-like
        meta : mapping
            With ``"names"`` and optionally ``"source"``.

        Returns
        -------
        LearntLimits

        Notes
        -----
        States without ``dwell_lower`` / ``dwell_upper`` (written before the dwell model)
        load with zero dwell weights, which is what their plain noisy-uniform fit assumed.
        """
        missing = [k for k in cls._ARRAYS if k not in arrays and k not in cls._OPTIONAL]
        if missing or "names" not in meta:
            raise ValueError(f"Learnt-limits state is missing {missing or ['names']}")
        kwargs = {k: np.asarray(arrays[k]) for k in cls._ARRAYS if k in arrays}
        return cls(names=tuple(meta["names"]), source=str(meta.get("source", "")), **kwargs)


def _per_dof_bounds(physical_bounds, names: Sequence[str]) -> list[tuple[float, float]]:
    if physical_bounds is None:
        return [DEFAULT_PHYSICAL_BOUNDS.get(n, _FALLBACK_BOUNDS) for n in names]
    if isinstance(physical_bounds, Mapping):
        return [
            tuple(physical_bounds.get(n, DEFAULT_PHYSICAL_BOUNDS.get(n, _FALLBACK_BOUNDS)))
            for n in names
        ]
    arr = np.asarray(physical_bounds, dtype=float)
    if arr.shape == (2,):
        return [(float(arr[0]), float(arr[1]))] * len(names)
    if arr.shape != (len(names), 2):
        raise ValueError(
            f"Expected physical_bounds of shape (2,) or ({len(names)}, 2), got {arr.shape}"
        )
    return [(float(a), float(b)) for a, b in arr]


def _fit_quietly(est: EndpointEstimator, x: np.ndarray) -> EndpointEstimator:
    """`EndpointEstimator.fit` without its warning (reported once by `estimate_limits`)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        return est.fit(x)


def estimate_limits(
    V: np.ndarray,
    names: Sequence[str] = ARM_DOF_NAMES,
    *,
    prior: str = "flat",
    reference: JointLimits | None = None,
    physical_bounds=None,
    random_state=None,
    source: str = "learnt (romkit.rom.limits)",
    executor: Executor | None = None,
    progress: Callable[[int, int], None] | None = None,
    **params,
) -> LearntLimits:
    """Learn the endpoints of every angle of a take (one `EndpointEstimator` per column).

    Parameters
    ----------
    V : array-like, shape (n_frames, n)
        Angles in radians, e.g. from `romkit.arm.take.arm_angles_from_motion`.
    names : sequence of str, length n, default ARM_DOF_NAMES
    prior : {"flat", "clinical"}, default "flat"
        With ``"clinical"`` each angle's prior is centred on `reference` (matched by name).
    reference : JointLimits, optional
        Clinical limits for ``prior="clinical"``; JARM 1995 by default.
    physical_bounds : None, (A, B), array of shape (n, 2) or mapping name -> (A, B)
        Default: `DEFAULT_PHYSICAL_BOUNDS` (each angle's domain).
    random_state : None, int or numpy Generator
        Seeds every angle's fit (independent streams).
    source : str
        Stored in the result.
    executor : concurrent.futures.Executor, optional
        Fits the angles in parallel (one task per angle; the estimators and their data
        are pickled to the workers). Results do not depend on it: each angle has its
        own seeded stream.
    progress : callable, optional
        Called as ``progress(done, total)`` after each angle.
    **params
        Passed to `EndpointEstimator` (``dwell``, ``n_walkers``, ``n_steps``, ``n_burn``,
        ``outlier_fraction``, ``prior_scale``, ``max_samples``, ...).

    Returns
    -------
    LearntLimits

    Warns
    -----
    ConvergenceWarning
        Once, naming the angles whose chains are too short.
    """
    V = np.asarray(V, dtype=float)
    if V.ndim == 1:
        V = V[:, None]
    names = tuple(names)
    if V.ndim != 2 or V.shape[1] != len(names):
        raise ValueError(f"Expected V of shape (n_frames, {len(names)}), got {V.shape}")
    bounds = _per_dof_bounds(physical_bounds, names)
    centres: list[tuple[float, float] | None] = [None] * len(names)
    if prior == "clinical":
        ref = jarm_1995_limits() if reference is None else reference
        idx = {n: i for i, n in enumerate(ref.names)}
        unknown = [n for n in names if n not in idx]
        if unknown:
            raise ValueError(f"No clinical reference for {unknown} in {ref.source!r}")
        centres = [(float(ref.lower[idx[n]]), float(ref.upper[idx[n]])) for n in names]
    seeds = np.random.SeedSequence(
        _as_rng(random_state).integers(2**63 - 1) if random_state is not None else None
    ).spawn(len(names))
    ests = [
        EndpointEstimator(
            prior=prior,
            prior_limits=centres[j],
            physical_bounds=bounds[j],
            random_state=np.random.default_rng(seeds[j]),
            **params,
        )
        for j in range(len(names))
    ]
    pending: list[Callable[..., EndpointEstimator]]
    if executor is None:
        pending = [lambda j=j, e=e: _fit_quietly(e, V[:, j]) for j, e in enumerate(ests)]
    else:
        pending = [executor.submit(_fit_quietly, e, V[:, j]).result for j, e in enumerate(ests)]
    rows = []
    for get in pending:
        rows.append(get())
        if progress is not None:
            progress(len(rows), len(names))
    bad = [n for n, e in zip(names, rows, strict=True) if not e.converged_]
    if bad:
        warnings.warn(
            f"MCMC chains shorter than {AUTOCORR_FACTOR:g} autocorrelation times for "
            f"{bad}; increase n_steps",
            ConvergenceWarning,
            stacklevel=2,
        )
    return LearntLimits(
        names=names,
        lower=np.array([e.lower_ for e in rows]),
        upper=np.array([e.upper_ for e in rows]),
        sigma=np.array([e.sigma_ for e in rows]),
        lower_interval=np.array([e.lower_interval_ for e in rows]),
        upper_interval=np.array([e.upper_interval_ for e in rows]),
        sigma_interval=np.array([e.sigma_interval_ for e in rows]),
        n_samples=np.array([e.n_samples_ for e in rows]),
        autocorr_time=np.array([e.autocorr_time_ for e in rows]),
        converged=np.array([e.converged_ for e in rows]),
        raw_min=np.array([e.raw_min_ for e in rows]),
        raw_max=np.array([e.raw_max_ for e in rows]),
        outlier_share=np.array([e.outlier_share_ for e in rows]),
        source=source,
        dwell_lower=np.array([e.dwell_lower_ for e in rows]),
        dwell_upper=np.array([e.dwell_upper_ for e in rows]),
    )
