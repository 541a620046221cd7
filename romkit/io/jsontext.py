"""Strict JSON text: never NaN or Infinity, which are not JSON."""

from __future__ import annotations

import json
import math
from typing import Any

__all__ = ["first_nonfinite", "json_text"]


def first_nonfinite(obj: Any, path: str = "") -> tuple[str, float] | None:
    """The key path (``winner.cost``, ``candidates[3].terms.density``) and value of the
    first NaN or infinite float in `obj`, or None if there is none.

    Parameters
    ----------
    obj : JSON-able
        Nested dicts, lists and tuples are searched; other values than floats are
        skipped.
    path : str
        The key path of `obj` itself (used by the recursion); ``""`` for the top.

    Returns
    -------
    tuple of (str, float) or None
        The key path (``"<top>"`` for `obj` itself) and the value.
    """
    if isinstance(obj, float):
        return None if math.isfinite(obj) else (path or "<top>", obj)
    if isinstance(obj, dict):
        items = ((f"{path}.{k}" if path else str(k), v) for k, v in obj.items())
    elif isinstance(obj, (list, tuple)):
        items = ((f"{path}[{i}]", v) for i, v in enumerate(obj))
    else:
        return None
    for where, v in items:
        found = first_nonfinite(v, where)
        if found is not None:
            return found
    return None


def json_text(obj: Any, what: str, **kwargs) -> str:
    """``json.dumps(obj, allow_nan=False)`` plus a newline, with a clear error.

    Parameters
    ----------
    obj : JSON-able
    what : str
        What is being written (a file name), for the error message.
    **kwargs
        Passed to `json.dumps` (for example ``indent``).

    Returns
    -------
    str
        The JSON text, ending in a newline.

    Raises
    ------
    ValueError
        Naming `what` and the key path of the first non-finite number.
    """
    found = first_nonfinite(obj)
    if found is not None:
        where, value = found
        raise ValueError(
            f"{what}: expected finite numbers, got {value} at {where}; not written "
            "(an input is probably out of range)"
        )
    return json.dumps(obj, allow_nan=False, **kwargs) + "\n"
