"""The ROM model shipped with romkit, and how it is made.

It is fitted on the synthetic sample takes of `mocap_samples/` (both arms of
``synth_arm_a``, ``synth_arm_b`` and the right arm of ``synth_arm_c``), whose
ground truth is known, so a fresh install can score and grasp without any
capture of the user's. Regenerate it from the repository root with

    python -m romkit.rom.default

The output is deterministic; a test checks the shipped file against a refit. Outside a
checkout (an installed wheel) the takes are read from the packaged examples
(`romkit.examples`) and the output file must be given: ``python -m romkit.rom.default
rom.npz`` (the installed package is never written to).
"""

from __future__ import annotations

import sys
from pathlib import Path

from romkit.rom.fitting import FitResult, fit_takes
from romkit.rom.model import DEFAULT_MODEL

__all__ = ["DEFAULT_TAKES", "fit_default_model", "main"]

#: The sample takes the default model is fitted on (relative to the repository root).
DEFAULT_TAKES = (
    "mocap_samples/synth_arm_a.bvh",
    "mocap_samples/synth_arm_b.bvh",
    "mocap_samples/synth_arm_c.bvh",
)


def fit_default_model(root: str | Path | None = None, *, jobs: int = 1) -> FitResult:
    """Fit the default model on the sample takes.

    Parameters
    ----------
    root : str or path-like, optional
        The repository root holding `DEFAULT_TAKES`; by default the takes are read from
        `romkit.examples.examples_root` (the checkout's ``mocap_samples`` or the wheel's
        packaged copy).
    jobs : int
        Worker processes for the fit (`fit_takes`); the model does not depend on it.

    Returns
    -------
    FitResult
        The fit; its model's provenance names the takes by `DEFAULT_TAKES`.
    """
    from romkit.examples import examples_root
    from romkit.synth import read_truth

    if root is None:
        base = examples_root()
        paths = [base / Path(p).relative_to("mocap_samples") for p in DEFAULT_TAKES]
    else:
        paths = [Path(root) / p for p in DEFAULT_TAKES]
    # Only the arms that explore (a one-arm take's other arm idles).
    sides = [tuple(read_truth(p)[1]["sides"]) for p in paths]
    # More importance draws than `romkit fit`'s default (a smaller Monte Carlo error), and
    # long chains should an angle fall back to emcee, so every angle converges.
    result = fit_takes(
        paths,
        sides_per_take=sides,
        random_state=0,
        limit_params={"n_draws": 4000, "n_steps": 4000},
        jobs=jobs,
    )
    if result.model is None:
        raise ValueError(f"no default take could be fitted from {paths}")
    # Provenance with repository-relative paths, so the file does not depend on where
    # the repository is.
    for take, rel in zip(result.model.provenance["takes"], DEFAULT_TAKES, strict=True):
        take["path"] = rel
    return result


def main(out: str | Path | None = None) -> Path:
    """Write the default model.

    Parameters
    ----------
    out : str or path-like, optional
        The model file; by default ``romkit/data/`` of the checkout. Required outside a
        checkout.

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    ValueError
        `out` is missing outside a checkout.
    """
    checkout = Path(__file__).resolve().parents[2]
    if out is None:
        if not (checkout / DEFAULT_TAKES[0]).is_file():
            raise ValueError(
                "outside a romkit checkout, give the output file: "
                "python -m romkit.rom.default rom.npz"
            )
        out = Path(__file__).resolve().parents[1] / "data" / DEFAULT_MODEL
    model = fit_default_model().model
    assert model is not None  # fit_default_model raises otherwise
    model.save(out, compress=False)  # read by every grasp: stored, ~40 ms faster to load
    return Path(out)


if __name__ == "__main__":
    try:
        print(main(sys.argv[1] if len(sys.argv) > 1 else None))
    except ValueError as exc:
        raise SystemExit(f"python -m romkit.rom.default: error: {exc}") from None
