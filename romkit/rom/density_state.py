"""A `SwingTwistDensity` (`romkit.rom.density`) as plain arrays and back (model files)."""

from __future__ import annotations

from typing import Any

import numpy as np

from romkit.rom.grid import SwingTwistStats
from romkit.rom.table import SwingTwistTable

__all__ = ["density_from_state", "state_of_density"]


def state_of_density(density: Any, include_stats: bool = False) -> dict:
    """The fitted density as plain arrays plus a JSON-able ``"params"`` dict.

    Parameters
    ----------
    density : SwingTwistDensity
        Fitted.
    include_stats : bool
        Also the binned statistics, as ``"stats.<name>"``.

    Returns
    -------
    dict
        See `SwingTwistDensity.get_state`.
    """
    g = density.grid_
    params = {
        "kind": "SwingTwistDensity", "axis": [float(a) for a in density.frame_[2]],
        "bandwidth": density.bandwidth, "twist_bandwidth": density.twist_bandwidth,
        "cv": density.cv, "cv_max_samples": density.cv_max_samples,
        "grid": [g.n_theta, g.n_phi, g.n_tau], "singular_tol": density.singular_tol,
        "bandwidth_": density.bandwidth_, "twist_bandwidth_": density.twist_bandwidth_,
        "n_frames_": density.n_frames_, "n_singular_": density.n_singular_,
    }  # fmt: skip
    out = {"params": params, "table": density.table_, "frame": density.frame_,
           "cv_bandwidths": density.cv_bandwidths_, "cv_scores": density.cv_scores_,
           "cv_twist_bandwidths": density.cv_twist_bandwidths_,
           "cv_twist_scores": density.cv_twist_scores_}  # fmt: skip
    if include_stats and density.stats_ is not None:
        out.update({f"stats.{k}": np.asarray(v) for k, v in density.stats_.get_state().items()})
    return out


def density_from_state(estimator_class: Any, state: dict) -> Any:
    """Rebuild a fitted density of class `estimator_class` from `state_of_density` output.

    Parameters
    ----------
    estimator_class : type
        `SwingTwistDensity` (passed in, so this module does not import it).
    state : dict
        What `state_of_density` returned (arrays may come back from a file).

    Returns
    -------
    SwingTwistDensity
        Fitted, without raw samples (no exact evaluation).
    """
    p = state["params"]
    if p.get("kind") != "SwingTwistDensity":
        raise ValueError(f"Expected a SwingTwistDensity state, got kind {p.get('kind')!r}")
    density = estimator_class(
        axis=p["axis"],
        bandwidth=p["bandwidth"],
        twist_bandwidth=p["twist_bandwidth"],
        cv=p["cv"],
        cv_max_samples=p["cv_max_samples"],
        grid=tuple(p["grid"]),
        keep_samples=False,
        singular_tol=p["singular_tol"],
    )
    tab = SwingTwistTable.from_state(state)  # checks the table's shape
    density.grid_, density.table_, density.frame_ = tab.grid, tab.table, tab.frame
    density.bandwidth_, density.twist_bandwidth_ = (
        float(p["bandwidth_"]),
        float(p["twist_bandwidth_"]),
    )
    density.n_frames_, density.n_singular_ = int(p["n_frames_"]), int(p["n_singular_"])
    for k in ("cv_bandwidths", "cv_scores", "cv_twist_bandwidths", "cv_twist_scores"):
        setattr(density, k + "_", np.asarray(state[k], dtype=float))
    sub = {k[6:]: v for k, v in state.items() if k.startswith("stats.")}
    density.stats_ = SwingTwistStats.from_state(sub) if sub else None
    density.samples_ = None
    density.n_features_in_ = 4
    return density
