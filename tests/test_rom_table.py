"""A loaded ROM model evaluates its tables without the scikit-learn estimators."""

from __future__ import annotations

import numpy as np
import pytest

from romkit.rom import RomModel
from romkit.rom.density import SwingTwistDensity
from romkit.rom.table import SwingTwistTable


def _quats(n: int, seed: int = 0) -> np.ndarray:
    q = np.random.default_rng(seed).normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def test_loaded_model_matches_its_estimators(tmp_path):
    path = tmp_path / "m.npz"
    RomModel.default().save(path)
    model = RomModel.load(path)
    q = _quats(500)
    # the tables answer first; the estimators, built afterwards, give the same values
    table_values = {j: model.log_pdf(j, q) for j in model.joints}
    assert model._densities is None  # not built by evaluating
    for j in model.joints:
        d = model.densities_[j]
        assert isinstance(d, SwingTwistDensity)
        np.testing.assert_array_equal(d.score_samples(q), table_values[j])
        assert np.isfinite(table_values[j]).all()
    assert model.densities_ is model.densities_  # built once


def test_table_from_state_round_trip_and_checks():
    d = RomModel.default().densities_["shoulder"]
    state = d.get_state()
    tab = SwingTwistTable.from_state(state)
    q = _quats(200, 1)
    np.testing.assert_array_equal(tab.score_samples(q), d.score_samples(q))
    # swing-twist input: the estimator's (which renormalises `sd`: rounding only)
    from romkit.rom.swing_twist import swing_twist_from_quat

    sd, tau, _ = swing_twist_from_quat(q, d.frame_[2])
    np.testing.assert_allclose(
        tab.score_swing_twist(sd @ d.frame_.T, tau), d.score_swing_twist(sd, tau), rtol=1e-12
    )
    bad = dict(state, table=state["table"][:-1])
    with pytest.raises(ValueError, match="Expected `table` to have shape"):
        SwingTwistTable.from_state(bad)
    with pytest.raises(ValueError, match="SwingTwistDensity state"):
        SwingTwistTable.from_state(dict(state, params={**state["params"], "kind": "x"}))
