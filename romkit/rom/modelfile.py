"""The ROM model file: a versioned ``.npz`` of plain arrays with a JSON header.

Layout: the array ``__header__`` holds UTF-8 JSON bytes (``format``, ``version``,
``romkit_version``, conventions, provenance and every estimator's parameters);
every other array is named ``<part>/<name>``. Nothing is pickled: files are read
with ``np.load(..., allow_pickle=False)``, and written atomically.
"""

from __future__ import annotations

import io
import json
import os
import zipfile
from typing import Any

import numpy as np

from romkit.io.atomic import atomic_write

__all__ = ["FORMAT", "VERSION", "RomModelFileError", "read_model_file", "write_model_file"]

FORMAT = "romkit-rom-model"
VERSION = 1


class RomModelFileError(ValueError):
    """A ROM model file cannot be read: corrupted, not a model, or of an unknown version."""


def write_model_file(
    path: str | os.PathLike, header: dict[str, Any], arrays: dict[str, np.ndarray]
) -> None:
    """Write a model file atomically.

    Parameters
    ----------
    path : str or path-like
    header : dict
        JSON-serialisable; ``format`` and ``version`` are added.
    arrays : dict of str to ndarray
        Numeric arrays (no object dtype).
    """
    head = {"format": FORMAT, "version": VERSION, **header}
    payload: dict[str, Any] = {
        "__header__": np.frombuffer(json.dumps(head).encode("utf-8"), dtype=np.uint8)
    }
    for k, a in arrays.items():
        arr = np.asarray(a)
        if arr.dtype == object:
            raise TypeError(f"Expected a numeric array for {k!r}, got dtype object")
        payload[k] = arr
    buf = io.BytesIO()
    np.savez_compressed(buf, **payload)
    with atomic_write(path, "wb") as fh:
        fh.write(buf.getvalue())


def read_model_file(path: str | os.PathLike) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Read a model file written by `write_model_file`.

    Returns
    -------
    header : dict
    arrays : dict of str to ndarray

    Raises
    ------
    RomModelFileError
        If the file is not a readable romkit ROM model of a known version.
    """
    spath = os.fspath(path)
    try:
        with np.load(spath, allow_pickle=False) as npz:
            if "__header__" not in npz.files:
                raise RomModelFileError(f"{spath}: not a romkit ROM model (no header)")
            raw = npz["__header__"]
            arrays = {k: npz[k] for k in npz.files if k != "__header__"}
    except RomModelFileError:
        raise
    except FileNotFoundError:
        raise
    except (OSError, ValueError, zipfile.BadZipFile, EOFError, KeyError) as exc:
        raise RomModelFileError(f"{spath}: not a readable romkit ROM model ({exc})") from None
    try:
        header = json.loads(raw.tobytes().decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise RomModelFileError(f"{spath}: corrupted model header ({exc})") from None
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        raise RomModelFileError(f"{spath}: not a romkit ROM model (format {header!r:.60})")
    version = header.get("version")
    if version != VERSION:
        raise RomModelFileError(
            f"{spath}: ROM model file version {version!r} is not supported "
            f"(this romkit reads version {VERSION})"
        )
    return header, arrays
