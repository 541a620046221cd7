"""Write `benchmarks/fit_baseline.json`: the limits of the code before the fast fit.

Run: ``python benchmarks/make_fit_baseline.py [--all-samples]`` (slow: ~2 CPU-min per take
and variant; it needs the git history).

The estimator is `romkit/rom/limits.py` of commit 9df02c2 (before the fast fit: raw
samples, 1000 steps), loaded from ``git show`` into a module of its own, run on the arm
angles today's romkit computes for each take (the angles' definitions changed since that
commit, e.g. the thorax frame: a baseline must see the same data). Recorded: its
defaults (``max_samples=3000``, ``random_state=0``: a seeded subset) as the top-level
fields and, with ``--all-samples``, on every sample (``all_samples``), the data the new
default fits. `bench_fit.py` compares like with like.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
OLD_COMMIT = "9df02c2"
TAKES = {
    "cmu/01_01": REPO.parent / "shared" / "mocap" / "cmu" / "01_01.bvh",
    "synth_arm_a": REPO / "mocap_samples" / "synth_arm_a.bvh",
}


def old_limits_module():
    """`romkit.rom.limits` of `OLD_COMMIT`, as a module named ``old_limits``."""
    src = subprocess.run(["git", "show", f"{OLD_COMMIT}:romkit/rom/limits.py"], cwd=REPO,
                         capture_output=True, text=True, check=True).stdout  # fmt: skip
    path = Path(tempfile.mkdtemp()) / "old_limits.py"
    path.write_text(src)
    spec = importlib.util.spec_from_file_location("old_limits", path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules["old_limits"] = mod
    spec.loader.exec_module(mod)
    return mod


def limits_dict(L, cpu: float) -> dict:
    """The fields `bench_fit.compare_limits` reads, and more."""
    return {
        "names": list(L.names), "lower": L.lower.tolist(), "upper": L.upper.tolist(),
        "lower_interval": L.lower_interval.tolist(), "upper_interval": L.upper_interval.tolist(),
        "sigma": L.sigma.tolist(), "converged": L.converged.tolist(),
        "autocorr_time": L.autocorr_time.tolist(), "n_samples": L.n_samples.tolist(),
        "cpu_s": {"limits": cpu},
    }  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--all-samples", action="store_true", help="also fit every sample")
    ap.add_argument("--out", type=Path, default=HERE / "fit_baseline.json")
    args = ap.parse_args()
    sys.path.insert(0, str(REPO))
    from romkit.io.atomic import atomic_write
    from romkit.rom.dataset import samples_from_file

    old = old_limits_module()
    res = {}
    for label, path in TAKES.items():
        V = samples_from_file(path).angles
        variants = [("defaults", 3000)] + ([("all_samples", None)] if args.all_samples else [])
        for key, m in variants:
            t0 = time.process_time()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                L = old.estimate_limits(V, max_samples=m, random_state=0)
            d = limits_dict(L, time.process_time() - t0)
            if key == "defaults":
                res[label] = d | {"note": f"estimate_limits of {OLD_COMMIT}, max_samples=3000, "
                                  "random_state=0, on today's arm angles"}  # fmt: skip
            else:
                res[label][key] = d
            print(label, key, f"{d['cpu_s']['limits']:.1f} CPU s", flush=True)
    with atomic_write(args.out) as fh:
        json.dump(res, fh, indent=2)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
