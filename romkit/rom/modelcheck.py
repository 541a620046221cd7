"""What a ROM model file may hold: the header's schema and each array's dtype, shape and values.

`array_specs` checks the JSON header of a model file (types, names, sizes) and returns,
for every array the header implies, the dtype kind, shape and value rule it must have;
`check_values` applies a rule to a decoded array. `romkit.rom.modelfile` checks every
array's declared dtype and shape against its spec before decompressing it, so a file
can never make romkit allocate more than the header's (bounded) grid implies. The
limits are listed in ``docs/rom.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NoReturn

import numpy as np

__all__ = [
    "LIMIT_ARRAYS",
    "MAX_CV_CANDIDATES",
    "MAX_GRID",
    "MAX_JOINTS",
    "MAX_TABLE_CELLS",
    "ArraySpec",
    "ModelHeaderError",
    "array_specs",
    "check_values",
]

#: Largest number of nodes of a density grid along one axis.
MAX_GRID = 1024
#: Largest number of cells of one density's log table (64 MiB of float32).
MAX_TABLE_CELLS = 2**24
#: Largest number of joints (densities) in one model.
MAX_JOINTS = 64
#: Largest number of cross-validated bandwidth candidates stored per density.
MAX_CV_CANDIDATES = 10_000
#: Largest number of angles with learnt limits.
MAX_LIMIT_DOFS = 64

_FRAME_TOL = 1e-6
#: Learnt-limits arrays: (trailing shape after n_dofs, dtype kinds, value rule).
LIMIT_ARRAYS: dict[str, tuple[tuple[int, ...], str, str]] = {
    "lower": ((), "fi", "finite"),
    "upper": ((), "fi", "finite"),
    "sigma": ((), "fi", "nonnegative"),
    "lower_interval": ((2,), "fi", "finite"),
    "upper_interval": ((2,), "fi", "finite"),
    "sigma_interval": ((2,), "fi", "nonnegative"),
    "n_samples": ((), "iu", "nonnegative"),
    "autocorr_time": ((3,), "fi", "any"),
    "converged": ((), "b", "any"),
    "raw_min": ((), "fi", "finite"),
    "raw_max": ((), "fi", "finite"),
    "outlier_share": ((), "fi", "fraction"),
    "dwell_lower": ((), "fi", "finite"),
    "dwell_upper": ((), "fi", "finite"),
}
_OPTIONAL_LIMIT_ARRAYS = ("dwell_lower", "dwell_upper")
_CV_ARRAYS = ("cv_bandwidths", "cv_scores", "cv_twist_bandwidths", "cv_twist_scores")


class ModelHeaderError(ValueError):
    """The header of a model file does not follow the schema (key path and problem)."""


@dataclass(frozen=True)
class ArraySpec:
    """What one array of a model file must be.

    Parameters
    ----------
    kinds : str
        Allowed numpy dtype kinds (``"f"``, ``"i"``, ``"u"``, ``"b"``).
    shape : tuple of int, or None
        The exact shape; None for a 1-D array of at most `max_len` items.
    rule : str
        ``"finite"``, ``"nonnegative"``, ``"fraction"``, ``"logtable"``, ``"rotation"``,
        ``"cv"`` or ``"any"`` (see `check_values`).
    required : bool
        Whether the file must hold the array (default True).
    max_len : int
        The most items of a 1-D array whose `shape` is None (default
        `MAX_CV_CANDIDATES`).
    alt_shape : tuple of int, or None
        Another accepted shape (``autocorr_time`` of older files: (n, 5)).
    """

    kinds: str
    shape: tuple[int, ...] | None
    rule: str
    required: bool = True
    max_len: int = MAX_CV_CANDIDATES
    alt_shape: tuple[int, ...] | None = None

    def accepts(self, dims: tuple[int, ...]) -> bool:
        """Whether an array of shape `dims` fits.

        Parameters
        ----------
        dims : tuple of int
            The array's shape, as its ``.npy`` header declares it.

        Returns
        -------
        bool
            `dims` is `shape` or `alt_shape`, or, with no `shape`, one dimension of
            at most `max_len`.
        """
        if self.shape is None:
            return len(dims) == 1 and dims[0] <= self.max_len
        return dims in (self.shape, self.alt_shape)


def _show(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _is_int(value: object) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _is_number(value: object) -> bool:
    return (
        isinstance(value, (int, float))
        and not isinstance(value, bool)
        and math.isfinite(float(value))
    )


def _fail(key: str, expected: str, got: object) -> NoReturn:
    raise ModelHeaderError(f"header {key}: expected {expected}, got {_show(got)}")


def _bandwidth(p: dict, key: str, name: str) -> None:
    v: Any = p.get(name)  # a decoded JSON value, checked below
    if v in ("cv", "rot"):
        return
    if not (_is_number(v) and v > 0):
        _fail(f"{key}.{name}", "'cv', 'rot' or a positive number", v)


def _joint(name: object, p: object) -> dict[str, ArraySpec]:
    if not isinstance(name, str) or not name or "/" in name or len(name) > 200:
        _fail("joints", "joint names (non-empty strings without '/')", name)
    key = f"joints.{name}"
    if not isinstance(p, dict):
        _fail(key, "a mapping of density parameters", p)
    if p.get("kind") != "SwingTwistDensity":
        _fail(f"{key}.kind", "'SwingTwistDensity'", p.get("kind"))
    axis = p.get("axis")
    if not (isinstance(axis, list) and len(axis) == 3 and all(_is_number(a) for a in axis)):
        _fail(f"{key}.axis", "3 finite numbers", axis)
    if not 1e-6 < math.hypot(*axis) < 1e6:
        _fail(f"{key}.axis", "a non-zero direction", axis)
    _bandwidth(p, key, "bandwidth")
    _bandwidth(p, key, "twist_bandwidth")
    for k in ("bandwidth_", "twist_bandwidth_"):
        if not (_is_number(p.get(k)) and p[k] > 0):
            _fail(f"{key}.{k}", "a positive finite number", p.get(k))
    if not (_is_int(p.get("cv")) and 2 <= p["cv"] <= 1000):
        _fail(f"{key}.cv", "an integer from 2 to 1000", p.get("cv"))
    cms = p.get("cv_max_samples")
    if cms is not None and not (_is_int(cms) and cms >= 1):
        _fail(f"{key}.cv_max_samples", "null or an integer >= 1", cms)
    if not (_is_number(p.get("singular_tol")) and 0 <= p["singular_tol"] < 1):
        _fail(f"{key}.singular_tol", "a number from 0 to 1", p.get("singular_tol"))
    for k in ("n_frames_", "n_singular_"):
        if not (_is_int(p.get(k)) and 0 <= p[k] < 2**62):
            _fail(f"{key}.{k}", "an integer >= 0", p.get(k))
    grid: Any = p.get("grid")  # a decoded JSON value, checked below
    ok = isinstance(grid, list) and len(grid) == 3 and all(_is_int(g) for g in grid)
    ok = ok and 2 <= grid[0] <= MAX_GRID and all(4 <= g <= MAX_GRID for g in grid[1:])
    ok = ok and grid[1] % 2 == 0
    if not ok:
        _fail(
            f"{key}.grid",
            f"[n_theta, n_phi, n_tau]: integers, n_theta >= 2, even n_phi >= 4, n_tau >= 4, "
            f"each <= {MAX_GRID}",
            grid,
        )
    shape = (grid[0] + 2, grid[1] + 1, grid[2] + 1)
    if math.prod(shape) > MAX_TABLE_CELLS:
        _fail(f"{key}.grid", f"a table of at most {MAX_TABLE_CELLS} cells", grid)
    specs = {
        f"{name}/table": ArraySpec("f", shape, "logtable"),
        f"{name}/frame": ArraySpec("f", (3, 3), "rotation"),
    }
    specs.update({f"{name}/{k}": ArraySpec("f", None, "cv") for k in _CV_ARRAYS})
    return specs


#: Most training frames a swivel density may store.
MAX_SWIVEL_SAMPLES = 200_000


def _swivel(p: object) -> dict[str, ArraySpec]:
    """Specs of the swivel density's arrays (`romkit.rom.conditional.SwivelDensity`)."""
    if not isinstance(p, dict):
        _fail("swivel", "a mapping of swivel density parameters", p)
    for k in ("bandwidth", "rotation_concentration", "kappa"):
        if not (_is_number(p.get(k)) and p[k] > 0):
            _fail(f"swivel.{k}", "a positive finite number", p.get(k))
    n: Any = p.get("n_samples")  # a decoded JSON value, checked here
    if not (_is_int(n) and 1 <= n <= MAX_SWIVEL_SAMPLES):
        _fail("swivel.n_samples", f"an integer from 1 to {MAX_SWIVEL_SAMPLES}", n)
    return {
        "swivel/features": ArraySpec("f", (n, 12), "finite"),
        "swivel/phi": ArraySpec("f", (n,), "finite"),
    }


def array_specs(header: dict[str, Any]) -> dict[str, ArraySpec]:
    """Check a model header's joints and limits; the arrays it implies.

    Parameters
    ----------
    header : dict
        The decoded JSON header (``format`` and ``version`` already checked).

    Returns
    -------
    dict of str to ArraySpec
        Keyed by array name (``"<joint>/table"``, ``"limits/lower"``, ...).

    Raises
    ------
    ModelHeaderError
        Naming the header key and what was expected.
    """
    joints = header.get("joints")
    if not isinstance(joints, dict) or not joints:
        _fail("joints", "a non-empty mapping of joint names to density parameters", joints)
    if len(joints) > MAX_JOINTS:
        _fail("joints", f"at most {MAX_JOINTS} joints", f"{len(joints)} joints")
    specs: dict[str, ArraySpec] = {}
    for name, params in joints.items():
        specs.update(_joint(name, params))
    for k in ("provenance", "conventions"):
        if k in header and not isinstance(header[k], dict):
            _fail(k, "a mapping", header[k])
    if "swivel" in header:
        specs.update(_swivel(header["swivel"]))
    if "feasible" in header:
        f = header["feasible"]
        fnames: Any = f.get("names") if isinstance(f, dict) else None  # checked below
        ok = isinstance(fnames, list) and 1 <= len(fnames) <= MAX_LIMIT_DOFS
        ok = ok and all(isinstance(n, str) and n for n in fnames)
        if not (ok and len(set(fnames)) == len(fnames)):
            _fail("feasible.names", f"1 to {MAX_LIMIT_DOFS} distinct angle names", fnames)
        if not isinstance(f.get("source", ""), str):
            _fail("feasible.source", "a string", f.get("source"))
        for k in ("lower", "upper"):
            specs[f"feasible/{k}"] = ArraySpec("f", (len(fnames),), "finite")
    if "limits" not in header:
        return specs
    meta = header["limits"]
    if not isinstance(meta, dict):
        _fail("limits", "a mapping with names and source", meta)
    names: Any = meta.get("names")  # a decoded JSON value, checked below
    ok = isinstance(names, list) and 1 <= len(names) <= MAX_LIMIT_DOFS
    ok = ok and all(isinstance(n, str) and n for n in names) and len(set(names)) == len(names)
    if not ok:
        _fail("limits.names", f"1 to {MAX_LIMIT_DOFS} distinct angle names", names)
    if not isinstance(meta.get("source", ""), str):
        _fail("limits.source", "a string", meta.get("source"))
    n = len(names)
    for k, (trail, kinds, rule) in LIMIT_ARRAYS.items():
        shape = (n, *trail)
        alt = (n, 5) if k == "autocorr_time" else None
        specs[f"limits/{k}"] = ArraySpec(
            kinds, shape, rule, k not in _OPTIONAL_LIMIT_ARRAYS, 0, alt
        )
    return specs


def check_values(name: str, arr: np.ndarray, spec: ArraySpec) -> str | None:
    """The problem with an array's values under its spec's rule, or None.

    Rules: ``finite`` (no NaN or inf); ``nonnegative`` (finite and >= 0); ``fraction``
    (in [0, 1]); ``logtable`` (a log density table: no NaN, no +inf, some finite
    values; -inf is a zero density); ``rotation`` (a proper rotation matrix within
    1e-6); ``cv`` (no NaN; scores may be -inf); ``any``. Boolean arrays pass every rule.

    Parameters
    ----------
    name : str
        The array's name in the model file (the caller names it in its message).
    arr : ndarray
    spec : ArraySpec
        Its ``rule`` is applied.

    Returns
    -------
    str or None
        The problem, for an error message, or None if the values are fine.
    """
    a = np.asarray(arr)
    if spec.rule == "any" or a.dtype.kind == "b":
        return None
    x = a if a.dtype.kind == "f" else a.astype(float)
    if spec.rule == "logtable":
        if np.isnan(x).any():
            return f"{int(np.isnan(x).sum())} NaN values in the log density table"
        if np.isposinf(x).any():
            return "+inf values in the log density table"
        if not np.isfinite(x).any():
            return "no finite value in the log density table (zero density everywhere)"
        return None
    if spec.rule == "cv":
        return "NaN values" if np.isnan(x).any() else None
    if not np.isfinite(x).all():
        return "non-finite values (NaN or inf)"
    if spec.rule == "nonnegative" and (x < 0).any():
        return "negative values"
    if spec.rule == "fraction" and ((x < 0) | (x > 1)).any():
        return "values outside [0, 1]"
    if spec.rule == "rotation":
        err = float(np.abs(x.T @ x - np.eye(3)).max())
        if err > _FRAME_TOL or np.linalg.det(x) < 0:
            return f"not a proper rotation matrix (orthonormality error {err:.3g})"
    return None
