"""Arm posture: the swivel-angle search (feasible arcs, scan, golden section) and prediction.

Given a wrist pose, the arm keeps one free parameter, the swivel angle about the
shoulder-wrist axis; this package finds the most natural one (`search_swivel`) and
predicts a take's swivel (`predict_swivel`). It uses `romkit.arm` (IK, costs, feasible
swivel intervals) and is used by `romkit.grasp` and `romkit.scene`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from romkit._lazy import lazy_exports

if TYPE_CHECKING:
    from romkit.posture.swivel import SwivelSearchResult, search_swivel
    from romkit.posture.swivel_predict import SwivelPrediction, predict_swivel

__all__ = ["SwivelPrediction", "SwivelSearchResult", "predict_swivel", "search_swivel"]

_WHERE = {
    "swivel": ("SwivelSearchResult", "search_swivel"),
    "swivel_predict": ("SwivelPrediction", "predict_swivel"),
}

__getattr__, __dir__ = lazy_exports(__name__, globals(), _WHERE)
