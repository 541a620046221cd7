"""Rig mapping files: which joints play which arm role, and the calibration frame.

A rig file is YAML (read with ``yaml.safe_load``), documented in docs/rigs.md::

    rest_frame: 465          # optional: the calibration frame
    left:                    # optional per side; a side left out is detected
      shoulder: CC_Base_L_Upperarm
      elbow: CC_Base_L_Forearm
      wrist: CC_Base_L_Hand
      hand: CC_Base_L_Hand   # optional: the joint moving the hand segment
      hand_end: CC_Base_L_Mid1
      clavicle: CC_Base_L_Clavicle
      thorax: CC_Base_Spine02
      twists: [CC_Base_L_ForearmTwist01]
    right:
      ...
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from romkit.skeleton.arms import MAPPING_ROLES

__all__ = ["RigMapping", "load_rig", "rig_from_dict"]

_SIDES = ("left", "right")


@dataclass(frozen=True)
class RigMapping:
    """Joint names per arm role and side, and an optional calibration frame.

    Parameters
    ----------
    sides : dict of str to dict
        ``"left"`` / ``"right"`` -> role -> joint name (``"twists"`` -> list).
        A side not given is detected.
    rest_frame : int or None
        The calibration frame (see `romkit.skeleton.calibration`).
    source : str or None
        The file it was read from.
    """

    sides: dict[str, dict] = field(default_factory=dict)
    rest_frame: int | None = None
    source: str | None = None

    def side(self, side: str) -> dict | None:
        """The role -> joint mapping of one side, or None (detect it).

        Parameters
        ----------
        side : {"left", "right"}

        Returns
        -------
        dict or None
            Role -> joint name (``"twists"`` -> list of names), or None if the
            mapping leaves the side out.
        """
        return self.sides.get(side)

    def where(self) -> str:
        """The mapping's name for error messages.

        Returns
        -------
        str
            ``"rig file <source>"``, or ``"rig mapping"`` without a `source`.
        """
        return f"rig file {self.source}" if self.source else "rig mapping"


def _fail(where: str, key: str, msg: str) -> ValueError:
    return ValueError(f"{where}: {key}: {msg}" if key else f"{where}: {msg}")


def rig_from_dict(data: object, source: str | None = None) -> RigMapping:
    """A `RigMapping` from the parsed contents of a rig file.

    Parameters
    ----------
    data : object
        The parsed YAML: a mapping with optional keys ``left``, ``right`` (role ->
        joint name; ``shoulder``, ``elbow`` and ``wrist`` required) and
        ``rest_frame`` (int).
    source : str, optional
        The file it was read from, for error messages and `RigMapping.source`.

    Returns
    -------
    RigMapping

    Raises
    ------
    ValueError
        Naming the key path and what was expected.
    """
    where = f"rig file {source}" if source else "rig mapping"
    if not isinstance(data, dict):
        got = type(data).__name__
        raise _fail(where, "", f"expected a mapping with left, right, rest_frame; got {got}")
    unknown = sorted(set(map(str, data)) - {"left", "right", "rest_frame"})
    if unknown:
        raise _fail(where, unknown[0], "unknown key; expected left, right or rest_frame")
    rest = data.get("rest_frame")
    if rest is not None and (isinstance(rest, bool) or not isinstance(rest, int)):
        raise _fail(where, "rest_frame", f"expected a frame number, got {rest!r}")
    sides = {}
    for side in _SIDES:
        if data.get(side) is None:
            continue
        roles = data[side]
        if not isinstance(roles, dict):
            raise _fail(where, side, f"expected a mapping of roles to joint names, got {roles!r}")
        for role, name in roles.items():
            key = f"{side}.{role}"
            if role not in MAPPING_ROLES:
                raise _fail(where, key, f"unknown role; expected one of {', '.join(MAPPING_ROLES)}")
            if role == "twists":
                ok = isinstance(name, list) and all(isinstance(n, str) for n in name)
                if not ok:
                    raise _fail(where, key, f"expected a list of joint names, got {name!r}")
            elif not isinstance(name, str) or not name:
                raise _fail(where, key, f"expected a joint name, got {name!r}")
        missing = [r for r in ("shoulder", "elbow", "wrist") if r not in roles]
        if missing:
            raise _fail(where, side, f"missing role(s) {', '.join(missing)}")
        sides[side] = dict(roles)
    return RigMapping(sides, rest, source)


def load_rig(path: str | os.PathLike | RigMapping | dict | None) -> RigMapping | None:
    """Read a rig file (or pass a `RigMapping` / dict through).

    Parameters
    ----------
    path : str, path-like, RigMapping, dict or None
        A YAML rig file; a `RigMapping` or None is returned as is, a dict is read
        with `rig_from_dict`.

    Returns
    -------
    RigMapping or None
        None if `path` is None.

    Raises
    ------
    ValueError
        If the file is not valid YAML or not a rig mapping (naming the file and key).
    OSError
        If the file cannot be read.
    """
    if path is None or isinstance(path, RigMapping):
        return path
    if isinstance(path, dict):
        return rig_from_dict(path)
    import yaml

    p = Path(path)
    try:
        data = yaml.safe_load(p.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = f" line {mark.line + 1}" if mark is not None else ""
        raise ValueError(f"rig file {p}:{line} not valid YAML ({exc})") from None
    return rig_from_dict(data, str(p))
