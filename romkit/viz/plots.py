"""Matplotlib pictures: the swivel cost of a grasp candidate and the candidates' costs.

The limit plots (`plot_limits`, `plot_endpoint_corner`) live in `romkit.viz.plots_limits`
and are re-exported here. Every function draws into ``ax`` (or ``axes`` / ``fig``) when
given, else a new figure, and returns what it drew into.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np

from romkit.viz.plots_limits import plot_endpoint_corner, plot_limits

__all__ = [
    "TRACE_COLOUR",
    "plot_candidate_costs",
    "plot_endpoint_corner",
    "plot_limits",
    "plot_swivel_cost",
    "plot_swivel_cost_presets",
]

#: Colour of the golden-section iterates.
TRACE_COLOUR = "red"


def _axes(ax, figsize=(6.4, 4.0)):
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    return plt.subplots(figsize=figsize, constrained_layout=True)[1]


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Start and end (inclusive) indices of the runs of True in `mask`."""
    m = np.concatenate([[False], np.asarray(mask, bool), [False]])
    d = np.diff(m.astype(int))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1, strict=True))


def _wrap_into(phi: np.ndarray, start: float) -> np.ndarray:
    return start + np.mod(np.asarray(phi, dtype=float) - start, 2.0 * np.pi)


def plot_swivel_cost(
    phi,
    terms: Mapping[str, np.ndarray],
    total,
    trace_phi=None,
    trace_cost=None,
    ax=None,
    *,
    weights: Mapping[str, float] | None = None,
    title: str | None = None,
    legend: bool = True,
):
    """Each cost term and the total along the swivel circle (the method's Figure 2).

    Parameters
    ----------
    phi : array-like, shape (m,)
        Swivel angles, radians, increasing (plotted in degrees).
    terms : mapping of str to array-like, shape (m,)
        Cost terms at `phi` (NaN or inf where infeasible).
    total : array-like, shape (m,)
        Total cost at `phi`; where it is not finite the swivel angle is infeasible
        (shaded grey).
    trace_phi, trace_cost : array-like, shape (k,), optional
        Golden-section iterates (e.g. a column of `SwivelSearchResult.trace_phi` /
        ``trace_cost``), drawn as red points joined in order, the last a red star.
        Angles are wrapped into ``[phi[0], phi[0] + 2 pi)`` (the solver's are unwrapped).
    ax : matplotlib Axes, optional
    weights : mapping of str to float, optional
        Multiply the terms (to show their contributions to the total).
    title : str, optional
    legend : bool

    Returns
    -------
    matplotlib Axes
        The red iterates are the line labelled ``"golden-section iterates"``.
    """
    ax = _axes(ax)
    phi = np.asarray(phi, dtype=float)
    x = np.degrees(phi)
    total = np.asarray(total, dtype=float)
    for i, (name, values) in enumerate(terms.items()):
        w = 1.0 if weights is None else float(weights.get(name, 1.0))
        y = w * np.asarray(values, dtype=float)
        label = name if w == 1.0 else f"{w:g} x {name}"
        ax.plot(x, np.where(np.isfinite(y), y, np.nan), lw=1.2, color=f"C{i}", label=label)
    ax.plot(x, np.where(np.isfinite(total), total, np.nan), lw=2.4, color="black", label="total")
    for k, (a, b) in enumerate(_runs(~np.isfinite(total))):
        ax.axvspan(
            x[max(a - 1, 0)],
            x[min(b + 1, x.size - 1)],
            color="0.85",
            zorder=0,
            label="infeasible" if k == 0 else None,
        )
    if trace_phi is not None and trace_cost is not None:
        tp = np.degrees(_wrap_into(np.ravel(trace_phi), phi[0]))
        tc = np.asarray(trace_cost, dtype=float).ravel()
        ax.plot(
            tp,
            tc,
            "o-",
            color=TRACE_COLOUR,
            ms=4,
            lw=0.8,
            zorder=5,
            label="golden-section iterates",
        )
        ax.plot(tp[-1:], tc[-1:], "*", color=TRACE_COLOUR, ms=14, zorder=6)
    ax.set_xlabel("swivel angle phi (deg)")
    ax.set_ylabel("cost")
    ax.set_xlim(x[0], x[-1])
    ylim = _feasible_ylim(terms, total, weights, trace_cost)
    if ylim is not None:
        ax.set_ylim(*ylim)
    if title:
        ax.set_title(title)
    if legend:
        ax.legend(fontsize="small", loc="best")
    return ax


def _feasible_ylim(terms, total, weights, trace_cost) -> tuple[float, float] | None:
    """Y limits that fit the curves over the feasible arc (where `total` is finite) and
    the iterates: the excluded arcs, whose terms can be far larger, are clipped."""
    total = np.asarray(total, dtype=float)
    ok = np.isfinite(total)
    if not ok.any():
        return None
    parts = [total[ok]]
    for name, values in terms.items():
        w = 1.0 if weights is None else float(weights.get(name, 1.0))
        y = w * np.asarray(values, dtype=float)[ok]
        parts.append(y[np.isfinite(y)])
    if trace_cost is not None:
        tc = np.asarray(trace_cost, dtype=float).ravel()
        parts.append(tc[np.isfinite(tc)])
    v = np.concatenate(parts)
    lo, hi = min(0.0, float(v.min())), float(v.max())
    pad = 0.08 * (hi - lo) or 1.0
    return lo - (pad if lo < 0 else 0.0), hi + pad


def _preset_curves(spec, phi):
    """(phi, terms, total, trace_phi, trace_cost) of a preset's callable or arrays."""
    if callable(spec):
        out = spec(phi)
        if isinstance(out, tuple):
            total, terms = out
        else:
            total, terms = out, {}
        return phi, dict(terms), np.asarray(total, float), None, None
    if isinstance(spec, Mapping):
        return (
            np.asarray(spec.get("phi", phi), float),
            dict(spec.get("terms", {})),
            np.asarray(spec["total"], float),
            spec.get("trace_phi"),
            spec.get("trace_cost"),
        )
    return tuple(spec) + (None,) * (5 - len(spec))


def plot_swivel_cost_presets(
    presets: Mapping[str, Callable | Mapping | tuple], phi=None, axes=None, *, sharey: bool = False
):
    """The swivel cost of one candidate side by side for several cost presets.

    Parameters
    ----------
    presets : mapping of str to callable, mapping or tuple
        Per preset name either a callable ``cost(phi)`` returning the total (m,) or
        ``(total, terms)``; or precomputed arrays as a mapping with ``"total"`` and
        optionally ``"phi"``, ``"terms"``, ``"trace_phi"``, ``"trace_cost"``; or a tuple
        ``(phi, terms, total[, trace_phi, trace_cost])``.
    phi : array-like, shape (m,), optional
        Swivel angles for the callables (default 721 points over ``[-pi, pi]``).
    axes : sequence of matplotlib Axes, optional
        One per preset.
    sharey : bool

    Returns
    -------
    fig : matplotlib Figure
    axes : list of matplotlib Axes
    """
    import matplotlib.pyplot as plt

    phi = np.linspace(-np.pi, np.pi, 721) if phi is None else np.asarray(phi, float)
    names = list(presets)
    if axes is None:
        fig, axes = plt.subplots(
            1,
            len(names),
            figsize=(5.2 * len(names), 3.8),
            sharey=sharey,
            constrained_layout=True,
            squeeze=False,
        )
        axes = list(axes[0])
    else:
        axes = list(np.ravel(axes))
        fig = axes[0].figure
    if len(axes) != len(names):
        raise ValueError(f"Expected {len(names)} axes, got {len(axes)}")
    for ax, name in zip(axes, names, strict=True):
        p, terms, total, tp, tc = _preset_curves(presets[name], phi)
        plot_swivel_cost(p, terms, total, tp, tc, ax=ax, title=f"preset {name!r}")
    return fig, axes


def plot_candidate_costs(
    table,
    ax=None,
    *,
    labels=None,
    feasible=None,
    best: int | None = None,
    weights: Mapping[str, float] | None = None,
):
    """The cost terms of every grasp candidate as stacked bars.

    Parameters
    ----------
    table : mapping of str to array-like, shape (n,), or SwivelSearchResult
        Cost terms per candidate (a result's ``terms``, ``feasible`` and ``best`` are
        used when it is passed).
    ax : matplotlib Axes, optional
    labels : sequence of str, optional
        Candidate names (default their indices).
    feasible : array-like of bool, shape (n,), optional
        Infeasible candidates get a grey hatched bar and no terms.
    best : int, optional
        Candidate marked with a star.
    weights : mapping of str to float, optional
        Multiply the terms (their contributions to the total).

    Returns
    -------
    matplotlib Axes
        One bar container per term, in order, labelled with the term's name.
    """
    if hasattr(table, "terms"):
        feasible = table.feasible if feasible is None else feasible
        best = table.best if best is None else best
        table = table.terms
    terms = {k: np.asarray(v, dtype=float).ravel() for k, v in table.items()}
    n = len(next(iter(terms.values()))) if terms else 0
    ok = np.ones(n, bool) if feasible is None else np.asarray(feasible, bool).ravel()
    ax = _axes(ax, figsize=(max(6.0, 0.35 * n + 2.0), 4.0))
    x = np.arange(n)
    up, down = np.zeros(n), np.zeros(n)
    for i, (name, v) in enumerate(terms.items()):
        w = 1.0 if weights is None else float(weights.get(name, 1.0))
        h = np.where(ok & np.isfinite(v), w * v, 0.0)
        base = np.where(h >= 0, up, down)
        ax.bar(x, h, bottom=base, color=f"C{i}", label=name, width=0.8)
        up, down = up + np.maximum(h, 0), down + np.minimum(h, 0)
    if np.any(~ok):
        height = float(np.max(up)) if np.any(up > 0) else 1.0
        ax.bar(
            x[~ok],
            np.full((~ok).sum(), height),
            color="0.85",
            hatch="//",
            edgecolor="0.5",
            width=0.8,
            label="infeasible",
        )
    if best is not None and 0 <= best < n:
        ax.plot([best], [up[best] * 1.04 + 1e-12], "*", color="black", ms=12, label="best")
    ax.set_xticks(x)
    ax.set_xticklabels(
        [str(i) for i in x] if labels is None else list(labels),
        rotation=90 if n > 12 else 0,
        fontsize="small",
    )
    ax.set_xlabel("candidate")
    ax.set_ylabel("cost" if weights is None else "weighted cost")
    ax.axhline(0, color="0.3", lw=0.6)
    ax.legend(fontsize="small", ncols=2)
    return ax
