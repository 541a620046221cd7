"""Text reports of a fitted ROM model (what `romkit fit` prints)."""

from __future__ import annotations

import numpy as np

from romkit.arm.joint_limits import jarm_1995_limits
from romkit.rom.model import RomModel

__all__ = ["format_model_report", "model_report_dict"]


def _deg(x: float) -> str:
    return f"{np.degrees(x) + 0.0:7.1f}"


def format_model_report(model: RomModel) -> str:
    """Per joint: samples and bandwidths; per DOF: learnt limits beside JARM 1995."""
    prov = model.provenance
    lines = []
    takes = prov.get("takes", [])
    frames = sum(sum(t.get("used", {}).values()) for t in takes)
    lines.append(f"ROM model from {len(takes)} take(s), {frames} arm samples (frames x sides)")
    lines.append("")
    lines.append("  joint      samples   swing kappa (spread)   twist nu (spread)")
    for j in model.all_joints:
        d = model.density_params(j)
        k, nu = d["bandwidth_"], d["twist_bandwidth_"]
        lines.append(
            f"  {j:<9} {d['n_frames_']:8d}   {k:9.4g} ({np.degrees(1 / np.sqrt(k)):4.1f} deg)"
            f"   {nu:9.4g} ({np.degrees(1 / np.sqrt(nu)):4.1f} deg)"
        )
    sw = getattr(model, "swivel", None)
    if sw is not None:
        lines.append("")
        lines.append(
            f"  swivel density p(phi | wrist pose): {sw.phi_.size} frames, position width "
            f"{sw.bandwidth_:g} arm lengths, hand rotation k {sw.rotation_concentration_:g}, "
            f"swivel kappa {sw.kappa_:g} ({np.degrees(1 / np.sqrt(sw.kappa_)):.1f} deg)"
        )
    lim = model.limits
    if lim is not None:
        ref = jarm_1995_limits()
        lines.append("")
        lines.append(
            "  DOF (degrees)                 learnt lower [95%]          learnt upper [95%]"
            "        JARM 1995"
        )
        for i, name in enumerate(lim.names):
            lo, hi = lim.lower_interval[i], lim.upper_interval[i]
            flag = "" if lim.converged[i] else "  (not converged)"
            lines.append(
                f"  {name:<28} {_deg(lim.lower[i])} [{_deg(lo[0])},{_deg(lo[1])}]"
                f"  {_deg(lim.upper[i])} [{_deg(hi[0])},{_deg(hi[1])}]"
                f"   {_deg(ref.lower[i])} {_deg(ref.upper[i])}{flag}"
            )
    return "\n".join(lines)


def _interval(a) -> list[float]:
    return [float(np.degrees(x)) for x in a]


def model_report_dict(model: RomModel) -> dict:
    """The report as JSON-able data (`romkit fit --json`), angles in degrees.

    Per joint: samples and the swing and twist bandwidths (concentrations, and the
    spread ``1 / sqrt(kappa)`` in degrees); per DOF: the learnt limits (posterior
    medians, 95% intervals, convergence) beside JARM 1995.

    Parameters
    ----------
    model : RomModel
        A fitted model.

    Returns
    -------
    dict
        ``"takes"``, ``"arm_samples"``, ``"skipped"``, ``"units"``, ``"joints"``
        (joint -> ``"samples"``, ``"swing_kappa"``, ``"swing_spread_deg"``,
        ``"twist_nu"``, ``"twist_spread_deg"``) and ``"limits"`` (DOF name ->
        ``"lower"``, ``"lower_95"``, ``"upper"``, ``"upper_95"``, ``"converged"``,
        ``"jarm1995"``), None when the model has no learnt limits.
    """
    prov = model.provenance
    takes = prov.get("takes", [])
    out: dict = {
        "takes": len(takes),
        "arm_samples": int(sum(sum(t.get("used", {}).values()) for t in takes)),
        "skipped": list(prov.get("skipped", [])),
        "units": {"angle": "deg"},
        "joints": {},
        "limits": None,
        "swivel": None,
    }
    sw = getattr(model, "swivel", None)
    if sw is not None:
        out["swivel"] = {
            "frames": int(sw.phi_.size),
            "position_bandwidth": float(sw.bandwidth_),
            "rotation_concentration": float(sw.rotation_concentration_),
            "kappa": float(sw.kappa_),
        }
    for j in model.all_joints:
        d = model.density_params(j)
        k, nu = float(d["bandwidth_"]), float(d["twist_bandwidth_"])
        out["joints"][j] = {
            "samples": int(d["n_frames_"]),
            "swing_kappa": k,
            "swing_spread_deg": float(np.degrees(1 / np.sqrt(k))),
            "twist_nu": nu,
            "twist_spread_deg": float(np.degrees(1 / np.sqrt(nu))),
        }
    lim = model.limits
    if lim is not None:
        ref = jarm_1995_limits()
        out["limits"] = {
            name: {
                "lower": float(np.degrees(lim.lower[i])),
                "lower_95": _interval(lim.lower_interval[i]),
                "upper": float(np.degrees(lim.upper[i])),
                "upper_95": _interval(lim.upper_interval[i]),
                "converged": bool(lim.converged[i]),
                "jarm1995": [float(np.degrees(ref.lower[i])), float(np.degrees(ref.upper[i]))],
            }
            for i, name in enumerate(lim.names)
        }
    return out
