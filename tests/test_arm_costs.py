"""Naturalness cost terms against values computed by hand with plain math."""

from __future__ import annotations

import math

import numpy as np
import pytest

from romkit.arm import (
    ArmModel,
    NaturalnessCost,
    density_cost,
    discomfort_cost,
    displacement_cost,
    potential_energy_cost,
)
from romkit.arm.costs import _pow100
from romkit.arm.joint_limits import JointLimits

G0 = 9.80665


def arm(side: str = "right") -> ArmModel:
    return ArmModel(
        side=side, shoulder=[0.0, 1.4, 0.0], thorax=np.eye(3), lengths=[0.3, 0.25, 0.1],
        masses=[2.0, 1.2, 0.4], com_fractions=[0.6, 0.4, 0.8],
    )  # fmt: skip


LIMITS = JointLimits(
    lower=[-1.0, 0.0, -1.0, 0.0, -1.5, -1.2, -1.0],
    upper=[3.0, 3.0, 1.4, 2.5, 1.5, 1.5, 0.4],
)


def test_displacement_by_hand():
    v = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7])
    neutral = np.array([0.0, 0.1, 0.0, 1.0, 0.0, 0.0, 0.0])
    w = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0])
    expected = sum(wi * (a - b) ** 2 for wi, a, b in zip(w, v, neutral, strict=True))
    assert displacement_cost(v, neutral, w) == pytest.approx(expected, rel=1e-14)
    out = displacement_cost(np.stack([v, neutral]), neutral, w)
    np.testing.assert_allclose(out, [expected, 0.0], rtol=1e-14)


@pytest.mark.parametrize("side", ["left", "right"])
def test_potential_energy_by_hand(side):
    a = arm(side)
    m1, m2, m3 = 2.0 * G0, 1.2 * G0, 0.4 * G0
    # arm hanging straight: zero
    assert potential_energy_cost(np.zeros(7), a) == pytest.approx(0.0, abs=1e-20)
    # arm forward horizontal, elbow straight: each CoM lifted by its distance from the shoulder
    v = np.zeros(7)
    v[0] = math.pi / 2
    expected = (m1 * 0.6 * 0.3) ** 2 + (m2 * (0.3 + 0.4 * 0.25)) ** 2 + (m3 * (0.55 + 0.08)) ** 2
    assert potential_energy_cost(v, a) == pytest.approx(expected, rel=1e-12)
    # only the elbow at 90 deg: the forearm and hand lifted by their CoM distances from the elbow
    v = np.zeros(7)
    v[3] = math.pi / 2
    expected = (m2 * 0.4 * 0.25) ** 2 + (m3 * (0.25 + 0.08)) ** 2
    assert potential_energy_cost(v, a) == pytest.approx(expected, rel=1e-12)
    # overhead: every CoM two CoM-distances higher
    v = np.zeros(7)
    v[0] = math.pi
    expected = (m1 * 2 * 0.18) ** 2 + (m2 * 2 * 0.4) ** 2 + (m3 * 2 * 0.63) ** 2
    assert potential_energy_cost(v, a) == pytest.approx(expected, rel=1e-12)


def test_potential_energy_nonnegative_and_matches_fk():
    rng = np.random.default_rng(20)
    v = rng.uniform(-3, 3, (2000, 7))
    a = arm()
    pe = potential_energy_cost(v, a)
    assert np.all(pe >= 0)
    fk = a.forward(v)
    # independent computation of the CoM heights from FK positions
    y0 = a.shoulder[1]
    com = [
        fk.shoulder + 0.6 * (fk.elbow - fk.shoulder),
        fk.elbow + 0.4 * (fk.wrist - fk.elbow),
        fk.wrist + 0.8 * (fk.hand_end - fk.wrist),
    ]
    rest = [y0 - 0.18, y0 - 0.3 - 0.1, y0 - 0.55 - 0.08]
    mg = np.array([2.0, 1.2, 0.4]) * G0
    ref = sum((mg[k] * (com[k][:, 1] - rest[k])) ** 2 for k in range(3))
    np.testing.assert_allclose(pe, ref, rtol=1e-10, atol=1e-12)


def _seed_by_hand(v, lo, hi, neutral, gamma):
    total = 0.0
    for x, a, b, n0, g in zip(v, lo, hi, neutral, gamma, strict=True):
        r = b - a
        qu = (0.5 * math.cos(5 * math.pi * (b - x) / r) + 1) ** 10
        ql = (0.5 * math.cos(5 * math.pi * (x - a) / r) + 1) ** 10
        total += g * ((x - n0) / r) ** 2 + 0.01 * qu + 0.01 * ql
    return total


def _marler_by_hand(v, lo, hi, neutral, gamma):
    total = 0.0
    for x, a, b, n0, g in zip(v, lo, hi, neutral, gamma, strict=True):
        r = b - a
        qu = (0.5 * math.sin(5.0 * (b - x) / r + 1.571) + 0.5) ** 100
        ql = (0.5 * math.sin(5.0 * (x - a) / r + 1.571) + 0.5) ** 100
        total += g * ((x - n0) / r) ** 2 + 1e6 * qu + 1e6 * ql
    return total / 1e6


def test_discomfort_presets_by_hand():
    lo, hi = list(LIMITS.lower), list(LIMITS.upper)
    neutral = [0.2, 0.3, 0.0, 1.0, 0.0, 0.1, -0.1]
    gamma = [1.0, 2.0, 0.5, 1.0, 3.0, 1.0, 1.0]
    rng = np.random.default_rng(21)
    vs = rng.uniform(LIMITS.lower, LIMITS.upper, (5, 7))
    vs[0] = LIMITS.upper  # at the limits
    vs[1] = LIMITS.lower + 0.02 * LIMITS.range  # in the last tenth
    for v in vs:
        seed = discomfort_cost(v, LIMITS, neutral, gamma, preset="seed")
        assert seed == pytest.approx(_seed_by_hand(list(v), lo, hi, neutral, gamma), rel=1e-12)
        marler = discomfort_cost(v, LIMITS, neutral, gamma)
        assert marler == pytest.approx(_marler_by_hand(list(v), lo, hi, neutral, gamma), rel=1e-10)
    batch = discomfort_cost(vs, LIMITS, neutral, gamma, preset="seed")
    assert batch.shape == (5,)


def test_marler_barrier_shape():
    lim = JointLimits(np.zeros(7), np.ones(7))
    zero = np.zeros(7)
    v = np.full(7, 0.5)
    v[0] = 1.0  # one angle at its upper limit: barrier ~1 (sin(1.571) ~ 1)
    assert discomfort_cost(v, lim, v, preset="marler2009") == pytest.approx(
        (0.5 * math.sin(1.571) + 0.5) ** 100 + 12 * (0.5 * math.sin(2.5 + 1.571) + 0.5) ** 100
        + (0.5 * math.sin(5.0 + 1.571) + 0.5) ** 100,
        rel=1e-10,
    )  # fmt: skip
    # a tenth of the range from the limit the barrier is already small: 0.9388^100 = 0.0018
    v[0] = 0.9
    q_tenth = (0.5 * math.sin(0.5 + 1.571) + 0.5) ** 100
    assert q_tenth == pytest.approx(0.00181, rel=1e-2)
    assert discomfort_cost(v, lim, v) == pytest.approx(
        q_tenth + (0.5 * math.sin(4.5 + 1.571) + 0.5) ** 100, rel=1e-10
    )
    # mid-range: essentially only the quadratic term divided by G
    assert discomfort_cost(np.full(7, 0.5), lim, zero) < 1e-5
    # seed: peaks inside the range, e.g. at 0.4 of the range from the upper limit
    assert discomfort_cost(np.full(7, 0.6), lim, np.full(7, 0.6), preset="seed") == pytest.approx(
        7 * 0.01 * (1.5**10 + (0.5 * math.cos(3 * math.pi) + 1) ** 10), rel=1e-12
    )
    with pytest.raises(ValueError, match="preset"):
        discomfort_cost(zero, lim, zero, preset="nope")


def test_pow100():
    x = np.linspace(0, 1, 101)
    np.testing.assert_allclose(_pow100(x), x**100, rtol=1e-13)


class ConstDensity:
    def __init__(self, p):
        self.p = np.asarray(p, dtype=float)

    def densities(self, v):
        return np.broadcast_to(self.p, np.shape(v)[:-1] + self.p.shape)


def test_density_by_hand():
    v = np.zeros((4, 7))
    # Printed form, max(1 / (p s), c) with s = 100, c = 100:
    #   p = 0.5 -> max(0.02, 100) = 100; 1e-4 -> max(100, 100) = 100; 2e-3 -> max(5, 100) = 100
    d = ConstDensity([0.5, 1e-4, 2e-3])
    np.testing.assert_allclose(density_cost(v, d, form="printed"), 300.0)
    pr = ConstDensity([1e-5, 1e-3])  # max(1000, 100) + max(10, 100)
    np.testing.assert_allclose(density_cost(v, pr, form="printed"), 1000.0 + 100.0)
    np.testing.assert_allclose(
        density_cost(v, ConstDensity([1e-3]), s=10.0, c=1.0, form="printed"), 100.0
    )
    assert np.isinf(density_cost(v[0], ConstDensity([0.0]), form="printed"))
    # Capped form (default), min(1 / (p s), c): 0.02 + 100 + 5, and 100 + 10.
    np.testing.assert_allclose(density_cost(v, d), 0.02 + 100.0 + 5.0)
    np.testing.assert_allclose(density_cost(v, pr), 100.0 + 10.0)
    np.testing.assert_allclose(density_cost(v[0], ConstDensity([0.0])), 100.0)  # capped at c
    with pytest.raises(ValueError, match="form"):
        density_cost(v, d, form="maximum")


def test_naturalness_cost_terms_and_total():
    a = arm()
    neutral = np.array([0.3, 0.2, 0.0, 1.2, 0.0, 0.0, 0.0])
    v = np.random.default_rng(22).uniform(LIMITS.lower, LIMITS.upper, (3, 4, 7))
    weights = {"displacement": 2.0, "potential": 0.01, "discomfort": 0.5}
    cost = NaturalnessCost(arm=a, limits=LIMITS, weights=weights, neutral=neutral)
    terms = cost.terms(v)
    assert set(terms) == {"displacement", "potential", "discomfort"}  # no density given
    np.testing.assert_allclose(terms["displacement"], displacement_cost(v, neutral))
    np.testing.assert_allclose(terms["potential"], potential_energy_cost(v, a))
    np.testing.assert_allclose(terms["discomfort"], discomfort_cost(v, LIMITS, neutral))
    expected = 2.0 * terms["displacement"] + 0.01 * terms["potential"] + 0.5 * terms["discomfort"]
    np.testing.assert_allclose(cost.total(v), expected, rtol=1e-14)
    assert cost.total(v).shape == (3, 4)
    dens = NaturalnessCost(
        arm=a, limits=LIMITS, weights={**weights, "density": 1e-3}, neutral=neutral,
        density=ConstDensity([1e-5]), preset="seed",
    )  # fmt: skip
    t2 = dens.terms(v)
    np.testing.assert_allclose(t2["density"], 100.0)  # capped: min(1 / (1e-5 * 100), 100)
    np.testing.assert_allclose(t2["discomfort"], discomfort_cost(v, LIMITS, neutral, preset="seed"))
    with pytest.raises(ValueError, match="missing"):
        NaturalnessCost(arm=a, limits=LIMITS, weights={"displacement": 1.0})
    with pytest.raises(ValueError, match="unknown"):
        NaturalnessCost(arm=a, limits=LIMITS, weights={**weights, "density": 1.0})
