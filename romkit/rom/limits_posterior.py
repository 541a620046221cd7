"""Learnt joint limits, the posterior of ``(L, U, log sigma[, wL, wU])`` and its start.

The model and its likelihood are in `romkit.rom.limits_likelihood`; this module adds
the priors, the fast evaluation over all walkers, the unbounded coordinates the
sampler moves in, and the posterior maximum the walkers start from.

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

import numpy as np
from scipy.special import expit, log_ndtr, logit, ndtr

from romkit.rom.limits_likelihood import (
    _DEEP,
    _DEEP_TOL,
    _LOG_2PI,
    _SQRT_2PI,
    endpoint_log_pdf,
)

__all__ = ["start_point"]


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


def start_point(
    post: _LogPosterior, x: np.ndarray, xatol: float = 1e-6, fatol: float = 1e-4
) -> np.ndarray:
    """Posterior maximum from the best trimmed min/max pair, as ``(L, U, log s[, w])``.

    Parameters
    ----------
    post : _LogPosterior
        The posterior of the sorted samples `x`.
    x : ndarray, shape (n,)
        The samples, sorted.
    xatol, fatol : float
        Nelder-Mead's tolerances in the parameters and the log-posterior (looser for a
        start that is polished afterwards, as the importance sampler's).

    Returns
    -------
    ndarray, shape (post.ndim,)
        The starting parameters of the walkers' ball.
    """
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
            "xatol": xatol,
            "fatol": fatol,
            "maxiter": 1000 * post.ndim,
        },
    )
    t = res.x if np.isfinite(nll(res.x)) and nll(res.x) < 1e300 else best
    return to_theta(t)
