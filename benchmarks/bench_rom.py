"""Benchmark: fitting swing-twist densities of 3 arm joints and evaluating them.

Run: ``python benchmarks/bench_rom.py [--frames 1000000] [--probe 1000] [--json OUT]``.

Each joint gets generated frames: a vMF mixture of swing directions around the rest axis and
a twist whose mean and spread depend on the swing angle, split into 10 "takes" fitted as a
map (`SwingTwistDensity.accumulate` per take) and a reduce (``+``), then `fit_stats`.
Evaluation is timed for the table and for the exact (unbinned) KDE on the same rotations;
the table's error is measured against the exact KDE where the density is above 1% of its
maximum (over the probe set). Figures are minima over repeats, medians beside them.

This times the density tables only (binning, bandwidth choice and smoothing), not what
`romkit fit` does as a whole (reading, arm angles, limits): `bench_fit.py` times the
command. The bandwidth choice (held-out log-likelihood over 13 concentrations, 5
contiguous folds, on the statistics' reservoir of at most 2000 samples) is timed with
the mask-free float32 scores `romkit` uses (`heldout_scores`) and with the masked
float64 reference (`heldout_loglik`), on the same reservoir, with the choices compared.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
from scipy.stats import vonmises_fisher

from romkit.io.atomic import atomic_write
from romkit.rom.density import SwingTwistDensity
from romkit.rom.kernels import (
    fold_labels,
    heldout_loglik,
    heldout_mask,
    heldout_scores,
    log_vm_norm,
    log_vmf_norm,
)
from romkit.rom.swing_twist import quat_from_swing_twist

JOINTS = {  # name: (rest bone axis, mixture means, concentrations)
    "shoulder": ([0.0, -1.0, 0.0], [[0.3, -0.9, 0.3], [-0.2, -0.6, 0.77], [0.8, 0.1, 0.5]],
                 [12.0, 20.0, 8.0]),
    "elbow_ball": ([0.0, -1.0, 0.0], [[0.0, -0.7, 0.7], [0.1, -0.2, 0.97]], [30.0, 15.0]),
    "wrist": ([0.0, -1.0, 0.0], [[0.4, -0.9, 0.0], [-0.4, -0.9, 0.1]], [25.0, 25.0]),
}  # fmt: skip


def generate(axis, means, kappas, n, seed):
    """Quaternions (n, 4) with swing from a vMF mixture and a swing-dependent twist."""
    rng = np.random.default_rng(seed)
    comp = rng.integers(0, len(means), n)
    d = np.empty((n, 3))
    for c, (mu, k) in enumerate(zip(means, kappas, strict=True)):  # over components
        sel = comp == c
        mu = np.asarray(mu, float) / np.linalg.norm(mu)
        d[sel] = vonmises_fisher(mu, k).rvs(int(sel.sum()), random_state=rng).reshape(-1, 3)
    lift = np.arccos(np.clip(d @ np.asarray(axis, float), -1, 1))
    tau = 0.8 * lift - 0.3 + rng.vonmises(0.0, 4.0 + 30.0 * lift, n)
    return quat_from_swing_twist(d, tau, axis)


def timed(fn, repeats):
    fn()
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t0)
    return min(ts), float(np.median(ts)), out


def bandwidth_choice(est: SwingTwistDensity) -> dict:
    """CPU s of the swing and twist selections, new vs reference, and both choices."""
    st = est.stats_
    d, tau, w = st.keep_dir, st.keep_tau, st.keep_w
    labels = fold_labels(d.shape[0], est.cv)
    g = np.minimum(d @ d.T - 1.0, 0.0)
    ct = np.cos(tau[:, None] - tau[None, :]) - 1.0
    ks, kn = est.cv_bandwidths_, est.cv_twist_bandwidths_
    kappa = float(ks[int(np.nanargmax(est.cv_scores_))])
    base = kappa * g

    def new():
        return (
            heldout_scores(g, w, labels, ks, log_vmf_norm),
            heldout_scores(ct, w, labels, kn, log_vm_norm, base, log_vmf_norm(kappa)),
        )

    def ref():
        mask = heldout_mask(labels)
        return (
            np.array([heldout_loglik(k * g + log_vmf_norm(k), w, mask) for k in ks]),
            np.array(
                [
                    heldout_loglik(base + log_vmf_norm(kappa) + v * ct + log_vm_norm(v), w, mask)
                    for v in kn
                ]
            ),
        )

    t0 = time.process_time()
    a = new()
    t1 = time.process_time()
    b = ref()
    t2 = time.process_time()
    same = all(int(np.nanargmax(x)) == int(np.nanargmax(y)) for x, y in zip(a, b, strict=True))
    diff = max(float(np.max(np.abs(x - y))) for x, y in zip(a, b, strict=True))
    return {
        "cv_new_s": t1 - t0,
        "cv_ref_s": t2 - t1,
        "cv_same_choice": same,
        "cv_max_score_diff": diff,
        "cv_samples": int(d.shape[0]),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--frames", type=int, default=1_000_000, help="frames per joint")
    ap.add_argument("--takes", type=int, default=10)
    ap.add_argument("--probe", type=int, default=1000, help="rotations for the exact KDE")
    ap.add_argument("--evals", type=int, default=2_000_000, help="rotations for the table")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", metavar="OUT")
    args = ap.parse_args()

    rows = []
    t_all = time.perf_counter()
    for j, (name, (axis, means, kappas)) in enumerate(JOINTS.items()):
        q = generate(axis, means, kappas, args.frames, seed=j)
        est = SwingTwistDensity(axis=axis)
        t0 = time.perf_counter()
        stats = None
        for part in np.array_split(q, args.takes):  # map ...
            s = est.accumulate(part)
            stats = s if stats is None else stats + s  # ... and reduce
        t_map = time.perf_counter() - t0
        est.fit_stats(stats)
        t_fit = time.perf_counter() - t0
        cv = bandwidth_choice(est)
        probe = generate(axis, means, kappas, args.probe, seed=100 + j)
        big = generate(axis, means, kappas, args.evals, seed=200 + j)
        tt, tt_med, _ = timed(lambda: est.score_samples(big), args.repeats)  # noqa: B023
        te, te_med, exact = timed(lambda: est.score_samples(probe, exact=True), 1)  # noqa: B023
        table = est.score_samples(probe)
        keep = exact > exact.max() + np.log(0.01)
        rel = np.abs(np.expm1(table[keep] - exact[keep]))
        rows.append({
            "joint": name, "frames": args.frames, "fit_s": t_fit, "map_reduce_s": t_map,
            "kappa": est.bandwidth_, "nu": est.twist_bandwidth_,
            "table_evals_per_s": args.evals / tt, "table_evals_per_s_median": args.evals / tt_med,
            "exact_evals_per_s": args.probe / te, "exact_evals_per_s_median": args.probe / te_med,
            "speedup": (args.evals / tt) / (args.probe / te),
            "median_rel_err": float(np.median(rel)), "p99_rel_err": float(np.percentile(rel, 99)),
            "probe_above_1pct": float(keep.mean()), **cv,
        })  # fmt: skip
    total = time.perf_counter() - t_all
    fit_total = sum(r["fit_s"] for r in rows)

    print(f"{'joint':12s} {'fit s':>7s} {'kappa':>8s} {'nu':>7s} {'table ev/s':>11s} "
          f"{'exact ev/s':>11s} {'speed-up':>9s} {'med err':>8s} {'p99 err':>8s}")  # fmt: skip
    for r in rows:
        print(f"{r['joint']:12s} {r['fit_s']:7.2f} {r['kappa']:8.1f} {r['nu']:7.1f} "
              f"{r['table_evals_per_s']:11.3g} {r['exact_evals_per_s']:11.3g} "
              f"{r['speedup']:9.3g} {r['median_rel_err']:8.2%} "
              f"{r['p99_rel_err']:8.2%}")  # fmt: skip
    for r in rows:
        print(f"bandwidth choice {r['joint']:10s}: {r['cv_new_s']:.2f} CPU s "
              f"(masked float64 reference {r['cv_ref_s']:.2f} s, "
              f"{r['cv_ref_s'] / max(r['cv_new_s'], 1e-9):.1f}x) on {r['cv_samples']} samples; "
              f"same choice: {r['cv_same_choice']}, max score difference "
              f"{r['cv_max_score_diff']:.1e}")  # fmt: skip
    ok_fit = fit_total <= 60.0
    ok_rate = min(r["table_evals_per_s"] for r in rows) >= 2e6
    ok_err = all(r["median_rel_err"] <= 0.01 and r["p99_rel_err"] <= 0.05 for r in rows)
    print(
        f"density tables only (bin + bandwidth + smooth, not `romkit fit`: see bench_fit.py) "
        f"of {len(rows)} joints x {args.frames} frames: {fit_total:.1f} s "
        f"(target <= 60 s: {'PASS' if ok_fit else 'FAIL'}); whole run {total:.1f} s"
    )
    print(
        f"table >= 2e6 evals/s: {'PASS' if ok_rate else 'FAIL'}; "
        f"error median <= 1%, p99 <= 5%: {'PASS' if ok_err else 'FAIL'}"
    )
    if args.json:
        out = {"rows": rows, "fit_total_s": fit_total, "run_s": total,
               "pass": {"fit": ok_fit, "rate": ok_rate, "error": ok_err}}  # fmt: skip
        with atomic_write(args.json) as fh:
            json.dump(out, fh, indent=2, allow_nan=False)


if __name__ == "__main__":
    main()
