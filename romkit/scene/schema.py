"""Validation helpers of the scene format: typed getters that collect every problem.

A `Checker` reads values out of the plain data `yaml.safe_load` gives and records a
problem, under the value's key path (``objects[1].radius``), for each one that does not
fit; the getters then return ``None`` and parsing goes on, so a scene with several
mistakes reports all of them at once. Lengths are converted from the scene's unit to
metres, angles from degrees to radians. `romkit.scene.model` turns the problems into a
`SceneError` and the unit warnings into `SceneUnitWarning`.
"""

from __future__ import annotations

import itertools
import math
import os
import re
from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

__all__ = ["MAX_MAGNITUDE", "UNIT_SCALE", "Checker", "item", "show", "sub"]

#: Metres per scene unit.
UNIT_SCALE: dict[str, float] = {"m": 1.0, "cm": 0.01, "mm": 0.001}
#: Largest magnitude of any number in a scene (in the file's units or degrees).
MAX_MAGNITUDE = 1e6

# PyYAML follows YAML 1.1, where ``1e-6`` (no dot) is a string, not a float.
_EXP_FLOAT = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+$")


def sub(key: str, name: str) -> str:
    """Key path of `name` inside the mapping at `key`."""
    return f"{key}.{name}" if key else name


def item(key: str, i: int) -> str:
    """Key path of item `i` of the list at `key`."""
    return f"{key}[{i}]"


def show(value: object) -> str:
    """A value as the YAML author wrote it, for messages."""
    if value is None:
        return "null"
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, Mapping):
        return "a mapping"
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        if len(value) > 6:
            return f"a list of {len(value)} items"
        return "[" + ", ".join(show(v) for v in value) + "]"
    if isinstance(value, (int, np.integer)) and abs(value) > 10**15:
        return f"an integer of {len(str(abs(int(value))))} digits"
    if isinstance(value, (int, float, np.integer, np.floating)):
        return f"{value:g}" if isinstance(value, (float, np.floating)) else str(value)
    return f"a {type(value).__name__}"


def _as_number(value: object) -> float | None:
    """A finite number of magnitude at most `MAX_MAGNITUDE`, else None."""
    if isinstance(value, (bool, np.bool_)):
        return None
    if not isinstance(value, (int, float, np.integer, np.floating, str)):
        return None
    if isinstance(value, str) and not _EXP_FLOAT.match(value.strip()):
        return None
    try:
        x = float(value)
    except OverflowError:  # an int like 10**400
        return None
    return x if math.isfinite(x) and abs(x) <= MAX_MAGNITUDE else None


def _number_kind(kind: str, value: object) -> str:
    """What a number was expected to be; with the magnitude bound if `value` is a number."""
    numeric = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(
        value, (bool, np.bool_)
    )
    numeric = numeric or (isinstance(value, str) and bool(_EXP_FLOAT.match(value.strip())))
    bound = f" (finite, magnitude <= {MAX_MAGNITUDE:g})" if numeric else ""
    return f"{kind or 'a number'}{bound}"


class Checker:
    """Typed getters that record problems under key paths instead of raising.

    Parameters
    ----------
    unit : {"m", "cm", "mm"}
        Unit of the scene's lengths.

    Attributes
    ----------
    errors : list of (str, str)
        ``(key path, what was expected)`` for each problem, in the order found.
    warnings : list of (str, str)
        Values that are valid but look like the wrong unit.
    """

    def __init__(self, unit: str = "m"):
        self.unit = unit
        self.scale = UNIT_SCALE[unit]
        self.errors: list[tuple[str, str]] = []
        self.warnings: list[tuple[str, str]] = []

    def error(self, key: str, message: str) -> None:
        """Record a problem at `key`."""
        self.errors.append((key, message))

    # ------------------------------------------------------------ structure
    def mapping(
        self,
        value: object,
        key: str,
        allowed: Iterable[str],
        required: Iterable[str] = (),
        expected: str = "a mapping",
    ) -> dict | None:
        """A mapping with only `allowed` keys and every `required` one.

        Unknown and missing keys are each recorded; the mapping is still returned
        (without the unknown keys) so its known keys can be checked too.
        """
        allowed = list(allowed)
        if not isinstance(value, Mapping):
            self.error(key, f"expected {expected}, got {show(value)}")
            return None
        out = {}
        for k, v in value.items():
            if not isinstance(k, str) or k not in allowed:
                name = k if isinstance(k, str) else show(k)
                self.error(sub(key, name), f"unknown key; expected one of {', '.join(allowed)}")
            else:
                out[k] = v
        for k in required:
            if k not in out:
                self.error(sub(key, k), "missing (required)")
        return out

    def sequence(self, value: object, key: str, what: str) -> list | None:
        """A list (or tuple or 1-D array)."""
        if isinstance(value, np.ndarray) and value.ndim == 1:
            return value.tolist()
        if isinstance(value, (list, tuple)):
            return list(value)
        self.error(key, f"expected {what}, got {show(value)}")
        return None

    # --------------------------------------------------------------- scalars
    def number(
        self,
        value: object,
        key: str,
        *,
        positive: bool = False,
        nonnegative: bool = False,
        low: float | None = None,
        high: float | None = None,
    ) -> float | None:
        """A finite number (an int or float; a string only in ``1e-6`` form)."""
        x = _as_number(value)
        kind = "a positive number" if positive else "a number >= 0" if nonnegative else ""
        if low is not None and high is not None:
            kind = f"a number from {low:g} to {high:g}"
        if x is None:
            self.error(key, f"expected {_number_kind(kind, value)}, got {show(value)}")
            return None
        bad = (positive and not x > 0) or (nonnegative and not x >= 0)
        bad = bad or (low is not None and x < low) or (high is not None and x > high)
        if bad:
            self.error(key, f"expected {kind}, got {show(value)}")
            return None
        return x

    def integer(self, value: object, key: str, minimum: int, maximum: int = 10**9) -> int | None:
        """An integer from `minimum` to `maximum` (not a bool, not a float)."""
        ok = isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))
        if not ok or not minimum <= value <= maximum:
            self.error(key, f"expected an integer from {minimum} to {maximum}, got {show(value)}")
            return None
        return int(value)

    def boolean(self, value: object, key: str) -> bool | None:
        """``true`` or ``false``."""
        if not isinstance(value, (bool, np.bool_)):
            self.error(key, f"expected true or false, got {show(value)}")
            return None
        return bool(value)

    def string(self, value: object, key: str, what: str = "a non-empty string") -> str | None:
        """A non-empty string."""
        if not isinstance(value, str) or not value.strip():
            self.error(key, f"expected {what}, got {show(value)}")
            return None
        return value

    def choice(self, value: object, key: str, options: Iterable[str]) -> str | None:
        """One of `options` (exact spelling)."""
        options = list(options)
        if not isinstance(value, str) or value not in options:
            self.error(key, f"expected one of {', '.join(options)}, got {show(value)}")
            return None
        return value

    def path(self, value: object, key: str, base: Path, what: str = "a file") -> Path | None:
        """An existing file, relative to `base`; returned absolute."""
        if not isinstance(value, (str, os.PathLike)) or not str(value).strip():
            self.error(key, f"expected the path of {what}, got {show(value)}")
            return None
        p = Path(value).expanduser()
        p = (p if p.is_absolute() else base / p).resolve()
        if not p.is_file():
            self.error(key, f"file not found: {p} (expected {what})")
            return None
        return p

    # --------------------------------------------------------------- vectors
    def vector(self, value: object, key: str, n: int = 3, what: str = "") -> np.ndarray | None:
        """A list of `n` finite numbers, as a float array."""
        what = what or f"a list of {n} numbers"
        seq = self.sequence(value, key, what)
        if seq is None:
            return None
        xs = [_as_number(v) for v in seq] if len(seq) == n else []
        if len(seq) != n or any(x is None for x in xs):
            bad = [v for v, x in zip(seq, xs, strict=False) if x is None][:1]
            bounded = _number_kind("", bad[0])[len("a number") :] if bad else ""
            self.error(key, f"expected {what}{bounded}, got {show(seq)}")
            return None
        return np.array(xs, dtype=float)

    def rotation(self, value: object, key: str) -> np.ndarray | None:
        """An orientation: ``{quaternion: [x, y, z, w]}`` or ``{euler, sequence, degrees}``.

        ``None`` (no orientation) is the identity. Returns a (3, 3) rotation matrix.
        """
        if value is None:
            return np.eye(3)
        d = self.mapping(value, key, ("quaternion", "euler", "sequence", "degrees"))
        if d is None:
            return None
        if ("quaternion" in d) == ("euler" in d):
            self.error(key, "expected exactly one of quaternion, euler")
            return None
        if "quaternion" in d:
            for k in ("sequence", "degrees"):
                if k in d:
                    self.error(sub(key, k), "only allowed with euler")
            q = self.vector(d["quaternion"], sub(key, "quaternion"), 4, "a quaternion [x, y, z, w]")
            if q is None:
                return None
            norm = float(np.linalg.norm(q))
            if norm < 1e-12:
                self.error(sub(key, "quaternion"), f"expected a non-zero quaternion, got {show(q)}")
                return None
            return Rotation.from_quat(q / norm).as_matrix()
        return self._euler(d, key)

    def _euler(self, d: dict, key: str) -> np.ndarray | None:
        seq = d.get("sequence")
        if "sequence" not in d:
            self.error(sub(key, "sequence"), "missing (required with euler: e.g. XYZ or xyz)")
            return None
        ok = (
            isinstance(seq, str)
            and 1 <= len(seq) <= 3
            and (set(seq) <= set("XYZ") or set(seq) <= set("xyz"))
        )
        ok = ok and all(a != b for a, b in itertools.pairwise(seq))
        if not ok:
            self.error(
                sub(key, "sequence"),
                "expected 1 to 3 axes, all upper case (intrinsic, e.g. XYZ) or all lower case "
                f"(extrinsic, e.g. xyz), no axis twice in a row, got {show(seq)}",
            )
            return None
        degrees = self.boolean(d.get("degrees", True), sub(key, "degrees"))
        angles = self.vector(d["euler"], sub(key, "euler"), len(seq), f"{len(seq)} angles")
        if angles is None or degrees is None:
            return None
        # (3, 3) on every scipy: older ones give (1, 3, 3) for one axis and one angle
        return Rotation.from_euler(seq, angles, degrees=degrees).as_matrix().reshape(3, 3)

    # --------------------------------------------------------------- lengths
    def length(self, value: object, key: str, *, positive: bool = True) -> float | None:
        """A length in the scene's unit, returned in metres."""
        x = self.number(value, key, positive=positive)
        return None if x is None else x * self.scale

    def point(self, value: object, key: str) -> np.ndarray | None:
        """A point ``[x, y, z]`` in the scene's unit, returned in metres."""
        v = self.vector(value, key, 3, "a point [x, y, z]")
        if v is None:
            return None
        v = v * self.scale
        self.plausible(key, float(np.linalg.norm(v)), "distance from the origin", 0.0, 20.0)
        return v

    def plausible(self, key: str, metres: float, what: str, low: float, high: float) -> None:
        """Warn if a length is outside ``[low, high]`` metres, naming a likelier unit."""
        if low <= metres <= high:
            return
        raw = metres / self.scale
        given = f"{raw:g} {self.unit}" + ("" if self.unit == "m" else f" ({metres:g} m)")
        fits = [u for u, s in UNIT_SCALE.items() if u != self.unit and low <= raw * s <= high]
        hint = f"; are the lengths in {' or '.join(fits)} rather than {self.unit}?" if fits else ""
        self.warnings.append(
            (key, f"{given} is implausible for a {what} (expected {low:g} to {high:g} m){hint}")
        )
