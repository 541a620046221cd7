"""Learnt joint limits: the endpoints of each arm angle's observed range, with uncertainty.

`estimate_limits` fits every angle of a take's samples (in parallel, optionally on an
executor) and returns `LearntLimits`, the medians and 95% intervals of the endpoints.
The model is in `romkit.rom.limits_likelihood` (its docstring states it), the
posterior in `romkit.rom.limits_posterior`, the estimator (`EndpointEstimator`) in
`romkit.rom.limits_sampler`: importance sampling (`romkit.rom.limits_importance`) by
default, emcee (`romkit.rom.limits_emcee`) as its fallback or on request; their public
names are importable from here too.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Executor

import numpy as np

from romkit.arm.angles import ARM_DOF_NAMES
from romkit.arm.joint_limits import DEFAULT_PHYSICAL_BOUNDS, JointLimits, jarm_1995_limits
from romkit.rom.limits_likelihood import (
    _FALLBACK_BOUNDS,
    BIN_FRACTION,
    DEFAULT_SIGMA_BOUNDS,
    bin_samples,
    endpoint_log_likelihood,
    endpoint_log_pdf,
    log_gauss_mass,
)
from romkit.rom.limits_result import LearntLimits
from romkit.rom.limits_sampler import (
    AUTOCORR_FACTOR,
    ConvergenceWarning,
    EndpointEstimator,
    _as_rng,
)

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
