"""Learnt joint limits, the sampler: `EndpointEstimator` fits one angle's endpoints.

The model is described in `romkit.rom.limits_likelihood`, the posterior, its fast
evaluation and the walkers' start in `romkit.rom.limits_posterior`. The default method
is importance sampling (`romkit.rom.limits_importance`, with a Pareto-k diagnostic);
emcee's `EnsembleSampler` is the fallback when that diagnostic is poor, and is used
throughout with ``method="emcee"``.
"""

from __future__ import annotations

import warnings

import numpy as np

from romkit.errors import RomkitWarning
from romkit.rom.limits_emcee import run_chain
from romkit.rom.limits_importance import fit_importance
from romkit.rom.limits_likelihood import (
    _FALLBACK_BOUNDS,
    BIN_FRACTION,
    DEFAULT_SIGMA_BOUNDS,
    bin_samples,
    endpoint_log_pdf,
)
from romkit.rom.limits_posterior import _LogPosterior, _Unbounded, start_point
from romkit.rom.limits_psis import weighted_quantiles

__all__ = [
    "AUTOCORR_FACTOR",
    "PARETO_K_MAX",
    "ConvergenceWarning",
    "EndpointEstimator",
]

#: A chain is converged when it is at least this many autocorrelation times long.
AUTOCORR_FACTOR = 50.0
#: Importance sampling is trusted when the Pareto shape of its weights is below this.
PARETO_K_MAX = 0.7


class ConvergenceWarning(RomkitWarning):
    """An MCMC chain is shorter than `AUTOCORR_FACTOR` autocorrelation times."""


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
    method : {"importance", "emcee"}, default "importance"
        ``"importance"``: importance sampling from t proposals at the posterior mode
        (`romkit.rom.limits_importance`), checked by the Pareto shape ``k`` of the
        weights and their effective sample size; when ``k >= PARETO_K_MAX`` (0.7), the
        effective sample size is below `min_ess` or the mode's Hessian is not negative
        definite, the fit falls back to the emcee chain (``method_ == "emcee"``).
        ``"emcee"``: always the emcee chain (`n_walkers`, `n_steps`, ...). Same
        posterior either way.
    n_draws : int, default 1000
        Importance draws per proposal (one or two proposals).
    min_ess : float, default 400
        Smallest effective sample size the importance draws may have.
    n_walkers : int, default 32
        emcee (as all the chain's settings below): number of walkers (at least twice
        the number of parameters: 10 with dwell, 6 without).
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
    method_ : {"importance", "emcee"}
        The method that gave the result (``"emcee"`` also when importance sampling's
        diagnostic failed).
    pareto_k_, ess_ : float
        Importance sampling's Pareto shape ``k`` and effective sample size (kept when
        they failed and emcee ran; NaN with ``method="emcee"``).
    chain_ : ndarray, shape (n_draws, k)
        Flat posterior draws, columns ``(lower, upper, sigma, dwell_lower, dwell_upper)``
        (``k = 5``), or the first three with ``dwell=False``: the chain, or an equally
        weighted (systematic) resample of the importance draws.
    log_prob_ : ndarray, shape (n_draws,)
        Log-posterior of each draw.
    autocorr_time_ : ndarray, shape (k,)
        emcee: integrated autocorrelation times in steps of the sampled ``(L, U, logit of
        log sigma[, wL, wU])`` (see `_Unbounded`). Importance sampling: draws per
        effective draw, ``n_steps_ / ess_``, in every column (a chain of ``N`` draws with
        autocorrelation time ``tau`` has ``N / tau`` effective draws).
    n_steps_ : int
        Steps kept (`n_steps`, or more when the chain was extended), or the number of
        importance draws.
    converged_ : bool
        emcee: ``n_steps_ >= 50 * max(autocorr_time_)``. Importance sampling: True (its
        diagnostic passed, ``pareto_k_ < PARETO_K_MAX`` and ``ess_ >= min_ess``).
    acceptance_fraction_ : float
        Mean acceptance fraction of the walkers (importance sampling: the fraction of
        draws inside the prior).
    map_ : ndarray, shape (k,)
        The posterior maximum ``(lower, upper, sigma[, wL, wU])`` the walkers started
        from; with importance sampling the mode in the sampler's coordinates (the
        proposals' centre).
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
        method: str = "importance",
        n_draws: int = 1000,
        min_ess: float = 400.0,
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
        self.method = method
        self.n_draws = n_draws
        self.min_ess = min_ess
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
        if self.method not in ("importance", "emcee"):
            raise ValueError(f'Expected method "importance" or "emcee", got {self.method!r}')
        if int(self.n_draws) < 100:
            raise ValueError(f"Expected n_draws >= 100, got {self.n_draws}")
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

    def _accept(self, pareto_k: float, ess: float) -> bool:
        """Importance draws are trusted: Pareto ``k < PARETO_K_MAX``, ESS >= `min_ess`."""
        return bool(pareto_k < PARETO_K_MAX and ess >= float(self.min_ess))

    # ---- fit -----------------------------------------------------------------------
    def fit(self, x: np.ndarray, y=None) -> EndpointEstimator:
        """Sample the posterior of ``(L, U, sigma)`` given the samples of one angle.

        By importance sampling (the default `method`), or with emcee when asked or
        when importance sampling's diagnostic is poor.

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
        fast = None
        if self.method == "importance":
            fast = fit_importance(posterior, x, width0, s_min, rng, int(self.n_draws))
        res = None if fast is None else fast.result
        if fast is not None and res is not None and self._accept(res.pareto_k, res.ess):
            t0, post, self.bin_width_ = fast.start, fast.post, fast.bin_width
            target = _Unbounded(post)
            self.method_ = "importance"
            self.pareto_k_, self.ess_ = float(res.pareto_k), float(res.ess)
            n = res.draws.shape[0]
            # Draws per effective draw: what tau is to a chain (ESS = draws / tau).
            self.autocorr_time_ = np.full(post.ndim, n / res.ess)
            self.n_steps_ = n
            self.converged_ = True
            self.acceptance_fraction_ = float(np.mean(np.isfinite(res.log_prob)))
            theta = target.to_theta(res.draws)
            theta[:, 2] = np.exp(theta[:, 2])
            q = weighted_quantiles(theta, res.weights, [0.025, 0.5, 0.975])
            # An equally weighted sample of the posterior (systematic resampling).
            cdf = np.cumsum(res.weights)
            pick = np.searchsorted(cdf, (rng.random() + np.arange(n)) / n * cdf[-1])
            pick = np.minimum(pick, n - 1)
            self.chain_ = theta[pick]
            self.log_prob_ = res.log_prob[pick] - target.log_jacobian(res.draws[pick])
        else:
            if res is not None:
                self.pareto_k_, self.ess_ = float(res.pareto_k), float(res.ess)
            else:
                self.pareto_k_, self.ess_ = np.nan, np.nan
            t0 = start_point(posterior(width0), x)
            self.bin_width_ = max(BIN_FRACTION * max(float(np.exp(t0[2])), s_min), width0)
            post = posterior(self.bin_width_)
            ch = run_chain(
                post, t0, x.size, rng, n_walkers=self.n_walkers, n_steps=self.n_steps,
                n_burn=self.n_burn, max_steps=self.max_steps, thin=self.thin,
                factor=AUTOCORR_FACTOR,
            )  # fmt: skip
            self.method_ = "emcee"
            self.autocorr_time_ = ch.autocorr_time
            self.n_steps_ = ch.n_steps
            self.converged_ = ch.converged
            self.acceptance_fraction_ = ch.acceptance_fraction
            self.log_prob_ = ch.log_prob
            flat = _Unbounded(post).to_theta(ch.draws)
            flat[:, 2] = np.exp(flat[:, 2])
            self.chain_ = flat
            q = np.percentile(flat, [2.5, 50.0, 97.5], axis=0)
        self.n_bins_ = int(post.x.size)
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
            tmax = float(np.max(self.autocorr_time_))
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
