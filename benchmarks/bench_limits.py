"""Benchmark: the learnt limits' importance sampling against emcee, per take.

Run: ``python benchmarks/bench_limits.py [TAKE ...] [--mocap DIR] [--json OUT]``.

For each take (default: ``cmu/01_01.bvh``, the four ``cmu/subject03`` AMC takes and the
sample takes of ``mocap_samples/``), `fit_takes` computes the arm angles and fits the
limits with the default method (importance sampling); then `estimate_limits` runs again on
the same angles with ``method="emcee"`` (the method before it, bit for bit: same start,
same seeds). Both in this process, CPU time (``time.process_time``) around each
`estimate_limits`. Printed per take: the two CPU figures and their ratio, how many of the
new medians (``L``, ``U``, ``sigma`` of 7 angles) lie inside emcee's 95% intervals, the
largest distance of an interval end to emcee's as a fraction of emcee's interval width,
and the rows outside those bounds (median outside, or an end off by more than 20%).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(REPO))

import romkit.rom.fitting as F  # noqa: E402
import romkit.rom.model as M  # noqa: E402
from romkit.rom.limits import estimate_limits  # noqa: E402

SIDES = ("lower", "upper", "sigma")


def compare(path: Path) -> dict:
    """Importance sampling (default) and emcee on one take's angles: CPU s and the rows."""
    seen: dict = {}

    def timed(V, *a, **k):
        seen["V"], seen["k"] = V, k
        t0 = time.process_time()
        r = estimate_limits(V, *a, **k)
        seen["t"] = time.process_time() - t0
        return r

    M.estimate_limits = timed
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            new = F.fit_takes([path], swivel=False).model.limits
            kw = {k: v for k, v in seen["k"].items() if k not in ("executor", "progress")}
            t0 = time.process_time()
            old = estimate_limits(seen["V"], method="emcee", **kw)
            t_old = time.process_time() - t0
    finally:
        M.estimate_limits = estimate_limits
    rows = []
    for i, name in enumerate(new.names):
        for side in SIDES:
            v, iv = float(getattr(new, side)[i]), getattr(new, f"{side}_interval")[i]
            ref = getattr(old, f"{side}_interval")[i]
            width = float(ref[1] - ref[0])
            rows.append({
                "angle": name, "side": side, "new": v, "new_95": iv.tolist(),
                "emcee": float(getattr(old, side)[i]), "emcee_95": ref.tolist(),
                "inside": bool(ref[0] <= v <= ref[1]),
                "end_error": float(np.max(np.abs(iv - ref)) / width) if width > 0 else 0.0,
            })  # fmt: skip
    tau = new.autocorr_time[:, 0]
    return {"cpu_importance": seen["t"], "cpu_emcee": t_old, "rows": rows,
            "converged": new.converged.tolist(),
            "draws_per_effective_draw": tau.tolist()}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("takes", nargs="*")
    ap.add_argument("--mocap", type=Path, default=REPO.parent / "shared" / "mocap")
    ap.add_argument("--json", metavar="OUT")
    args = ap.parse_args()
    takes = [Path(t) for t in args.takes] or [
        args.mocap / "cmu" / "01_01.bvh",
        *sorted((args.mocap / "cmu" / "subject03").glob("*.amc")),
        *sorted((REPO / "mocap_samples").glob("*.bvh")),
    ]
    res = {}
    for path in takes:
        r = res[str(path)] = compare(path)
        rows = r["rows"]
        inside = sum(x["inside"] for x in rows)
        worst = max(x["end_error"] for x in rows)
        print(f"{path.name:16s} limits CPU s: importance {r['cpu_importance']:6.2f}, emcee "
              f"{r['cpu_emcee']:6.2f} ({r['cpu_emcee'] / r['cpu_importance']:5.1f}x); "
              f"{inside}/{len(rows)} medians inside emcee's 95%; interval ends within "
              f"{worst:.2f} of emcee's width", flush=True)  # fmt: skip
        for x in rows:
            if not x["inside"] or x["end_error"] > 0.2:
                d = np.degrees
                print(f"    {x['angle']} {x['side']}: {d(x['new']):.2f} "
                      f"{np.round(d(x['new_95']), 2)} deg, emcee {d(x['emcee']):.2f} "
                      f"{np.round(d(x['emcee_95']), 2)}")  # fmt: skip
    if args.json:
        from romkit.io.atomic import atomic_write

        with atomic_write(args.json) as fh:
            json.dump(res, fh, indent=2)


if __name__ == "__main__":
    main()
