"""Matplotlib pictures of joint limits: per-DOF histograms with learnt and reference limits,
and a corner plot of an endpoint posterior."""

from __future__ import annotations

import numpy as np

from romkit.dofs import ARM_DOF_NAMES

__all__ = ["plot_endpoint_corner", "plot_limits"]


def _as_limits(model_or_limits):
    """(limits or None, learnt: bool) from a RomModel, LearntLimits or JointLimits."""
    lim = getattr(model_or_limits, "limits", model_or_limits)
    return lim, hasattr(lim, "lower_interval")


def _learnt_pdf(lim, i: int, x: np.ndarray) -> np.ndarray:
    from romkit.rom.limits_likelihood import endpoint_log_pdf

    dl = 0.0 if lim.dwell_lower is None else lim.dwell_lower[i]
    du = 0.0 if lim.dwell_upper is None else lim.dwell_upper[i]
    return np.exp(
        endpoint_log_pdf(
            x, lim.lower[i], lim.upper[i], lim.sigma[i], dwell_lower=dl, dwell_upper=du
        )
    )


def plot_limits(
    angles,
    model_or_limits=None,
    reference="jarm",
    axes=None,
    *,
    bins: int = 40,
    names=None,
    kde: bool = True,
):
    """Per DOF: the data's histogram, densities, the learnt and the reference limits.

    Parameters
    ----------
    angles : array-like, shape (n, k)
        Angles in radians (k = 7 arm angles, v0..v6); plotted in degrees.
    model_or_limits : RomModel, LearntLimits or JointLimits, optional
        Learnt limits (a model's ``limits``): their posterior median endpoints as solid
        lines, the 95% posterior intervals of both endpoints as shaded bands, and the
        fitted noisy-uniform endpoint density of each angle. `JointLimits` give lines only.
    reference : JointLimits, "jarm" or None
        Reference limits drawn as dashed black lines (default JARM 1995).
    axes : array of matplotlib Axes, optional
        At least k axes (default a grid of 2 rows).
    bins : int
        Histogram bins (counts; densities are scaled to counts).
    names : sequence of str, optional
        Panel titles (default the learnt limits' names or `ARM_DOF_NAMES`).
    kde : bool
        Also draw a Gaussian KDE of the data (``scipy.stats.gaussian_kde``), labelled so.

    Returns
    -------
    fig : matplotlib Figure
    axes : ndarray of matplotlib Axes
        The first k hold one histogram each (``ax.patches`` from ``ax.hist``).
    """
    import matplotlib.pyplot as plt
    from scipy.stats import gaussian_kde

    v = np.asarray(angles, dtype=float)
    if v.ndim != 2:
        raise ValueError(f"Expected `angles` to have shape (n, k), got {v.shape}")
    k = v.shape[1]
    lim, learnt = _as_limits(model_or_limits)
    if isinstance(reference, str):
        from romkit.arm.joint_limits import jarm_1995_limits

        if reference != "jarm":
            raise ValueError(f'Expected reference JointLimits, "jarm" or None, got {reference!r}')
        reference = jarm_1995_limits()
    if names is None:
        names = lim.names if lim is not None else ARM_DOF_NAMES[:k]
    if axes is None:
        cols = int(np.ceil(k / 2))
        fig, axes = plt.subplots(2, cols, figsize=(3.6 * cols, 6.2), constrained_layout=True)
    axes = np.asarray(axes).ravel()
    fig = axes[0].figure
    if axes.size < k:
        raise ValueError(f"Expected at least {k} axes, got {axes.size}")
    for i in range(k):
        ax = axes[i]
        x = np.degrees(v[:, i][np.isfinite(v[:, i])])
        _, edges, _ = ax.hist(x, bins=bins, color="0.75", label="data")
        width = edges[1] - edges[0]
        lo_view, hi_view = edges[0], edges[-1]
        for bound in (lim, reference):
            if bound is not None:
                lo_view = min(lo_view, np.nanmin(np.degrees(bound.lower[i])) - 5)
                hi_view = max(hi_view, np.nanmax(np.degrees(bound.upper[i])) + 5)
        grid = np.linspace(lo_view, hi_view, 400)
        if kde and x.size > 2 and np.ptp(x) > 0:
            ax.plot(
                grid,
                gaussian_kde(x)(grid) * x.size * width,
                "--",
                color="0.35",
                lw=1,
                label="KDE of the data",
            )
        if lim is not None:
            lo, hi = np.degrees(lim.lower[i]), np.degrees(lim.upper[i])
            if learnt:
                ax.axvspan(
                    *np.degrees(lim.lower_interval[i]),
                    color="C0",
                    alpha=0.25,
                    label="lower 95% interval",
                )
                ax.axvspan(
                    *np.degrees(lim.upper_interval[i]),
                    color="C1",
                    alpha=0.25,
                    label="upper 95% interval",
                )
                pdf = _learnt_pdf(lim, i, np.radians(grid)) * np.radians(width) * x.size
                ax.plot(grid, pdf, color="C2", lw=1.4, label="learnt endpoint density")
            ax.axvline(lo, color="C0", lw=1.6, label="learnt limits")
            ax.axvline(hi, color="C1", lw=1.6)
        if reference is not None:
            ref = [reference.lower[i], reference.upper[i]]
            for j, val in enumerate(r for r in ref if np.isfinite(r)):
                ax.axvline(
                    np.degrees(val),
                    color="black",
                    ls="--",
                    lw=1.2,
                    label="JARM reference" if j == 0 else None,
                )
        ax.set_xlim(lo_view, hi_view)
        ax.set_title(str(names[i]).replace("_", " "), fontsize="medium")
        ax.set_xlabel("degrees")
    axes[0].set_ylabel("frames")
    handles, labels = axes[0].get_legend_handles_labels()
    spare = axes[k:]
    if spare.size:
        spare[0].legend(handles, labels, loc="center", fontsize="small")
        for ax in spare:
            ax.set_axis_off()
    else:
        fig.legend(handles, labels, loc="outside lower center", ncols=4, fontsize="small")
    return fig, axes


def plot_endpoint_corner(
    chain,
    fig=None,
    *,
    labels=("L", "U", "sigma"),
    degrees: bool = True,
    bins: int = 40,
    truths=None,
):
    """A corner plot of an endpoint posterior: histograms and pairwise hexbins.

    Parameters
    ----------
    chain : array-like, shape (n, d)
        Posterior samples, e.g. ``(L, U, sigma)`` in radians (an `EndpointEstimator`'s
        flattened chain).
    fig : matplotlib Figure, optional
        Filled with a d x d grid of axes (default a new figure).
    labels : sequence of str
    degrees : bool
        Show radians as degrees.
    bins : int
    truths : array-like, shape (d,), optional
        Values marked with lines (same units as `chain`).

    Returns
    -------
    fig : matplotlib Figure
    axes : ndarray, shape (d, d)
        Lower triangle used; diagonal histograms (``ax.patches``), upper triangle hidden.
    """
    import matplotlib.pyplot as plt

    c = np.asarray(chain, dtype=float)
    if c.ndim != 2:
        raise ValueError(f"Expected `chain` to have shape (n, d), got {c.shape}")
    d = c.shape[1]
    if degrees:
        c = np.degrees(c)
        truths = None if truths is None else np.degrees(np.asarray(truths, dtype=float))
    labels = list(labels) + [f"x{i}" for i in range(len(labels), d)]
    if fig is None:
        fig = plt.figure(figsize=(2.4 * d, 2.4 * d), constrained_layout=True)
    axes = fig.subplots(d, d, squeeze=False)
    unit = " (deg)" if degrees else ""
    for i in range(d):
        for j in range(d):
            ax = axes[i, j]
            if j > i:
                ax.set_axis_off()
                continue
            if i == j:
                ax.hist(c[:, i], bins=bins, color="C0", histtype="stepfilled", alpha=0.7)
                ax.set_yticks([])
            else:
                ax.hexbin(c[:, j], c[:, i], gridsize=bins // 2, cmap="Blues", mincnt=1)
                if truths is not None:
                    ax.axhline(truths[i], color="C3", lw=1)
            if truths is not None:
                ax.axvline(truths[j], color="C3", lw=1)
            if i == d - 1:
                ax.set_xlabel(labels[j] + unit)
            if j == 0 and i > 0:
                ax.set_ylabel(labels[i] + unit)
    return fig, axes
