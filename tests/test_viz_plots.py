"""matplotlib pictures of romkit.viz hold the data they were given."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest

from romkit.rom import RomModel, jarm_1995_limits
from romkit.rom.swing_twist import wrap_angle
from romkit.viz import (
    hpd_thresholds,
    plot_candidate_costs,
    plot_endpoint_corner,
    plot_limits,
    plot_swivel_cost,
    plot_swivel_cost_presets,
)
from romkit.viz.rom_data import fibonacci_sphere, haar_rotvec_jacobian, rotvec_grid


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def _curve():
    phi = np.linspace(-np.pi, np.pi, 361)
    terms = {"a": 1 + np.cos(phi - 0.5), "b": 0.5 * (1 - np.cos(phi))}
    total = terms["a"] + terms["b"]
    total[:20] = np.inf
    trace_phi = np.array([0.9, 0.5, 0.3, 0.35, 0.34]) + 2 * np.pi  # unwrapped, as the solver's
    return phi, terms, total, trace_phi, np.interp(wrap_angle(trace_phi), phi, total)


def test_swivel_cost_iterates_are_the_trace():
    phi, terms, total, tp, tc = _curve()
    ax = plot_swivel_cost(phi, terms, total, tp, tc)
    (red,) = [ln for ln in ax.lines if ln.get_label() == "golden-section iterates"]
    assert red.get_color() == "red"
    np.testing.assert_allclose(red.get_xdata(), np.degrees(wrap_angle(tp)))
    np.testing.assert_allclose(red.get_ydata(), tc)
    (tot,) = [ln for ln in ax.lines if ln.get_label() == "total"]
    np.testing.assert_allclose(tot.get_xdata(), np.degrees(phi))
    assert np.isnan(tot.get_ydata()[:20]).all()
    assert {"a", "b", "total"} <= {ln.get_label() for ln in ax.lines}


def test_swivel_cost_presets_callables_and_arrays():
    phi, terms, total, tp, tc = _curve()
    fig, axes = plot_swivel_cost_presets(
        {
            "seed": lambda p: (np.cos(p) + 2, {"c": np.cos(p)}),
            "marler2009": {
                "phi": phi,
                "terms": terms,
                "total": total,
                "trace_phi": tp,
                "trace_cost": tc,
            },
        },
    )
    assert len(axes) == 2 and axes[1].figure is fig
    (red,) = [ln for ln in axes[1].lines if ln.get_label() == "golden-section iterates"]
    np.testing.assert_allclose(red.get_ydata(), tc)


def test_candidate_costs_stack_and_hatch():
    table = {"displacement": np.array([1.0, 2.0, np.nan, 0.5]), "discomfort": np.ones(4)}
    feasible = np.array([True, True, False, True])
    ax = plot_candidate_costs(table, feasible=feasible, best=3)
    heights = {c.get_label(): [p.get_height() for p in c.patches] for c in ax.containers}
    np.testing.assert_allclose(heights["displacement"], [1, 2, 0, 0.5])
    np.testing.assert_allclose(heights["discomfort"], [1, 1, 0, 1])
    (hatched,) = [c for c in ax.containers if c.get_label() == "infeasible"]
    assert len(hatched.patches) == 1 and hatched.patches[0].get_hatch() == "//"


def test_limits_histograms_equal_numpy():
    rng = np.random.default_rng(0)
    angles = rng.uniform(-1, 1, size=(500, 7))
    model = RomModel.default()
    _, axes = plot_limits(angles, model, bins=25)
    for i in range(7):
        counts, _ = np.histogram(np.degrees(angles[:, i]), bins=25)
        heights = [p.get_height() for p in axes[i].patches[:25]]
        np.testing.assert_allclose(heights, counts)
        ref = jarm_1995_limits()
        xs = [
            ln.get_xdata()[0]
            for ln in axes[i].lines
            if ln.get_linestyle() == "--" and ln.get_color() == "black"
        ]
        expect = [np.degrees(v) for v in (ref.lower[i], ref.upper[i]) if np.isfinite(v)]
        np.testing.assert_allclose(sorted(xs), sorted(expect))
    assert axes[7].get_legend() is not None


def test_corner_plot():
    rng = np.random.default_rng(1)
    chain = rng.normal(size=(400, 3)) * [0.01, 0.02, 0.003] + [-0.5, 1.5, 0.05]
    _, axes = plot_endpoint_corner(chain, truths=[-0.5, 1.5, 0.05])
    assert axes.shape == (3, 3)
    assert not axes[0, 1].axison
    assert len(axes[1, 0].collections) == 1  # hexbin
    assert len(axes[0, 0].patches) == 1  # a stepfilled histogram


def test_hpd_and_measures():
    # Uniform density on the sphere: the 50% superlevel set is any half; threshold = the value.
    x = fibonacci_sphere(2000)
    p = np.where(x[:, 2] > 0, 2.0, 1.0)
    t = hpd_thresholds(p, 4 * np.pi / 2000, [0.5, 0.99])
    assert t[0] == 2.0 and t[1] == 1.0
    pts, h = rotvec_grid(40)
    inside = np.linalg.norm(pts, axis=1) <= np.pi
    haar = np.sum(haar_rotvec_jacobian(pts[inside])) * h**3
    assert haar == pytest.approx(8 * np.pi**2, rel=0.03)


def test_swivel_cost_is_scaled_to_the_feasible_arc():
    """Excluded arcs (where the total is not finite) can have terms far larger than the
    feasible arc's; the y-axis fits the feasible arc and the iterates, clipping them."""
    phi, terms, total, tp, tc = _curve()
    terms["a"][:20] = 900.0  # an excluded arc's term, as the limit barriers give
    ax = plot_swivel_cost(phi, terms, total, tp, tc)
    lo, hi = ax.get_ylim()
    feasible_max = max(np.nanmax(total[np.isfinite(total)]), terms["a"][20:].max())
    assert feasible_max <= hi < 1.2 * feasible_max < 900.0
    assert lo <= 0.0 and lo <= tc.min() and tc.max() <= hi
    # The excluded arc is still drawn, only clipped by the axes.
    (a,) = [ln for ln in ax.lines if ln.get_label() == "a"]
    assert np.nanmax(a.get_ydata()) == 900.0
