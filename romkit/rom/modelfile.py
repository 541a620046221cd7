"""The ROM model file: a versioned ``.npz`` of plain arrays with a JSON header.

Layout: the array ``__header__`` holds UTF-8 JSON bytes (``format``, ``version``,
``romkit_version``, conventions, provenance and every estimator's parameters);
every other array is named ``<part>/<name>``. Nothing is pickled: files are read
with ``np.load(..., allow_pickle=False)``, and written atomically.
"""

from __future__ import annotations

import io
import json
import math
import os
import re
import stat
import struct
import zipfile
import zlib
from typing import IO, Any, Literal

import numpy as np

from romkit.io.atomic import atomic_write
from romkit.io.jsontext import json_text
from romkit.rom.modelcheck import ArraySpec, ModelHeaderError, array_specs, check_values

__all__ = [
    "CONVENTIONS",
    "FORMAT",
    "VERSION",
    "RomModelFileError",
    "read_model_file",
    "write_model_file",
]

FORMAT = "romkit-rom-model"
VERSION = 2
#: Versions this romkit reads: 1 (no swivel density), 2 (optional ``swivel``).
READ_VERSIONS = (1, 2)
#: Size limits of a model file (docs/rom.md): the file, its zip members, the JSON
#: header, one array and all arrays (bytes, uncompressed as declared).
MAX_FILE_BYTES = 256 * 2**20
MAX_MEMBERS = 4096
MAX_HEADER_BYTES = 2**20
MAX_ARRAY_BYTES = 64 * 2**20
MAX_TOTAL_BYTES = 256 * 2**20
_MAX_NPY_HEADER = 4096
_EOCD_SEARCH = 22 + 65535
_HEADER_SPEC = ArraySpec("u", None, "any", max_len=MAX_HEADER_BYTES)


class RomModelFileError(ValueError):
    """A ROM model file cannot be read: corrupted, not a model, or of an unknown version."""


#: The conventions every model file states in its header.
CONVENTIONS = {
    "quaternions": "scalar-last (x, y, z, w), as scipy.spatial.transform.Rotation",
    "units": "radians",
    "arm_joints": {
        "shoulder": "upper arm relative to the thorax frame (side frame: x lateral, y up, "
        "z forward; zero posture arm hanging)",
        "elbow": "forearm relative to the upper arm",
        "wrist": "hand relative to the forearm",
    },
    "bone_axis": [0.0, -1.0, 0.0],
}


def write_model_file(
    path: str | os.PathLike,
    header: dict[str, Any],
    arrays: dict[str, np.ndarray],
    *,
    overwrite: bool = True,
    compress: bool = True,
) -> None:
    """Write a model file atomically.

    Parameters
    ----------
    path : str or path-like
    header : dict
        JSON-serialisable; ``format`` and ``version`` are added.
    arrays : dict of str to ndarray
        Numeric arrays (no object dtype).
    overwrite : bool, default True
        Whether an existing file may be replaced (`FileExistsError` if not).
    compress : bool, default True
        Deflate the members (`np.savez_compressed`), or store them (`np.savez`).
    """
    head = {"format": FORMAT, "version": VERSION, **header}
    text = json_text(head, os.fspath(path))
    payload: dict[str, Any] = {
        "__header__": np.frombuffer(text.rstrip().encode("utf-8"), dtype=np.uint8)
    }
    for k, a in arrays.items():
        arr = np.asarray(a)
        if arr.dtype == object:
            raise TypeError(f"Expected a numeric array for {k!r}, got dtype object")
        payload[k] = arr
    buf = io.BytesIO()
    (np.savez_compressed if compress else np.savez)(buf, **payload)
    with atomic_write(path, "wb", overwrite=overwrite) as fh:
        fh.write(buf.getvalue())


def read_model_file(path: str | os.PathLike) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Read a model file written by `write_model_file`, checking it before decompressing.

    The JSON header is read and checked first (`romkit.rom.modelcheck.array_specs`:
    types, version, joints, grid sizes); then every array's declared dtype, shape and
    size (zip directory and ``.npy`` header) is checked against what the header implies
    before its data is decompressed, and its values after. Nothing is unpickled.

    Returns
    -------
    header : dict
    arrays : dict of str to ndarray

    Raises
    ------
    RomModelFileError
        If the file is not a readable romkit ROM model of a known version; the
        message names the file and the problem.
    FileNotFoundError
        If the file does not exist.
    """
    spath = os.fspath(path)
    st = os.stat(spath)
    if not stat.S_ISREG(st.st_mode):
        raise RomModelFileError(f"{spath}: not a regular file")
    if st.st_size > MAX_FILE_BYTES:
        raise RomModelFileError(
            f"{spath}: {st.st_size} bytes, larger than a ROM model may be ({MAX_FILE_BYTES})"
        )
    try:
        with open(spath, "rb") as fh:
            _check_zip_directory(fh, st.st_size)
            with zipfile.ZipFile(fh) as zf:
                return _read_members(zf)
    except _Bad as exc:
        raise RomModelFileError(f"{spath}: {exc}") from None
    except ModelHeaderError as exc:
        raise RomModelFileError(f"{spath}: {exc}") from None
    except (zipfile.BadZipFile, zlib.error, EOFError, OSError) as exc:
        raise RomModelFileError(f"{spath}: not a readable romkit ROM model ({exc})") from None
    except (ValueError, NotImplementedError, RuntimeError, KeyError, struct.error) as exc:
        # zipfile's own checks of a corrupted directory (unsupported method, bad entry)
        raise RomModelFileError(f"{spath}: not a readable romkit ROM model ({exc})") from None


class _Bad(Exception):
    """A problem with the file's contents (the message names it; the caller adds the path)."""


def _check_zip_directory(fh: IO[bytes], size: int) -> None:
    """Refuse a file whose zip end record is missing or lists too many members."""
    tail = min(size, _EOCD_SEARCH)
    fh.seek(size - tail)
    data = fh.read(tail)
    at = data.rfind(b"PK\x05\x06")
    if at < 0 or len(data) - at < 22:
        raise _Bad("not a readable romkit ROM model (not a complete zip archive, as .npz are)")
    n_members = struct.unpack("<H", data[at + 10 : at + 12])[0]
    if n_members > MAX_MEMBERS:
        raise _Bad(f"the archive lists {n_members} members, more than a model has ({MAX_MEMBERS})")
    fh.seek(0)


def _read_members(zf: zipfile.ZipFile) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    infos: dict[str, zipfile.ZipInfo] = {}
    for zi in zf.infolist():
        if not zi.filename.endswith(".npy") or zi.filename[:-4] in infos:
            raise _Bad(f"not a romkit ROM model (unexpected or repeated member {zi.filename!r})")
        if zi.compress_type not in (zipfile.ZIP_STORED, zipfile.ZIP_DEFLATED) or zi.flag_bits & 1:
            raise _Bad(f"member {zi.filename!r}: unsupported compression or encryption")
        infos[zi.filename[:-4]] = zi
    if "__header__" not in infos:
        raise _Bad("not a romkit ROM model (no header)")
    raw = _read_array(zf, infos.pop("__header__"), _HEADER_SPEC, MAX_HEADER_BYTES)
    header = _parse_header(raw.tobytes())
    specs = array_specs(header)
    for name in infos:
        if name not in specs:
            raise _Bad(f"unexpected array {name!r} (not implied by the header)")
    missing = [k for k, s in specs.items() if s.required and k not in infos]
    if missing:
        raise _Bad(f"missing arrays {missing[:5]}")
    declared = sum(zi.file_size for zi in infos.values())
    if declared > MAX_TOTAL_BYTES:
        raise _Bad(f"arrays declare {declared} bytes, more than a model may ({MAX_TOTAL_BYTES})")
    arrays = {}
    for name, zi in infos.items():
        spec = specs[name]
        arr = _read_array(zf, zi, spec, MAX_ARRAY_BYTES)
        problem = check_values(name, arr, spec)
        if problem:
            raise _Bad(f"array {name!r}: {problem}")
        arrays[name] = arr
    return header, arrays


_NPY_HEADER = re.compile(
    r"\{'descr': '([<>|=][a-z]\d{1,2})', 'fortran_order': (True|False), "
    r"'shape': \(((?:\d{1,12}, ?)*\d{0,12})\), ?\}\s*"
)


def _read_array(
    zf: zipfile.ZipFile,
    zi: zipfile.ZipInfo,
    spec: ArraySpec,
    max_bytes: int,
) -> np.ndarray:
    """One ``.npy`` member, its header checked against the spec before its data is read."""
    name = zi.filename[:-4]
    if zi.file_size > max_bytes + 1024:
        raise _Bad(f"array {name!r} declares {zi.file_size} bytes, more than allowed ({max_bytes})")
    with zf.open(zi) as fh:
        pre = fh.read(10)
        if len(pre) < 10 or pre[:6] != b"\x93NUMPY" or pre[6] not in (1, 2, 3):
            raise _Bad(f"array {name!r}: not a .npy array")
        if pre[6] == 1:
            hlen, skip = struct.unpack("<H", pre[8:10])[0], 0
        else:
            hlen, skip = struct.unpack("<I", pre[8:10] + fh.read(2))[0], 2
        if hlen > _MAX_NPY_HEADER:
            raise _Bad(f"array {name!r}: .npy header of {hlen} bytes")
        text = fh.read(hlen).decode("latin-1")
        m = _NPY_HEADER.fullmatch(text)
        if "'descr': '|O'" in text:
            raise _Bad(f"array {name!r}: object arrays are refused (they would need unpickling)")
        if m is None:
            raise _Bad(f"array {name!r}: unreadable .npy header {text[:60]!r}")
        dtype = np.dtype(m.group(1))
        dims = tuple(int(d) for d in m.group(3).replace(" ", "").split(",") if d)
        got = f"dtype {dtype.str}, shape {dims}"
        if dtype.kind not in spec.kinds or dtype.itemsize > 8:
            raise _Bad(f"array {name!r}: expected a dtype of kind {spec.kinds!r}, got {got}")
        if not spec.accepts(dims):
            want = spec.shape or f"(n,) with n <= {spec.max_len}"
            raise _Bad(f"array {name!r}: expected shape {want}, got {got}")
        nbytes = math.prod(dims) * dtype.itemsize
        if nbytes > max_bytes or 10 + skip + hlen + nbytes != zi.file_size:
            raise _Bad(f"array {name!r}: {got} does not match its declared size {zi.file_size}")
        data = fh.read(nbytes)
    if len(data) != nbytes:
        raise _Bad(f"array {name!r}: truncated data")
    order: Literal["C", "F"] = "F" if m.group(2) == "True" else "C"
    return np.frombuffer(data, dtype=dtype).reshape(dims, order=order)


def _finite_float(text: str) -> float:
    x = float(text)
    if not math.isfinite(x):
        raise _Bad(f"corrupted model header (number {text[:30]!r} is out of range)")
    return x


def _no_constant(text: str) -> None:
    raise _Bad(f"corrupted model header (non-finite number {text})")


def _parse_header(raw: bytes) -> dict[str, Any]:
    try:
        header = json.loads(
            raw.decode("utf-8"), parse_float=_finite_float, parse_constant=_no_constant
        )
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError, ValueError) as exc:
        raise _Bad(f"corrupted model header ({type(exc).__name__}: {exc})") from None
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        got = header.get("format") if isinstance(header, dict) else header
        raise _Bad(f"not a romkit ROM model (format {got!r:.60})")
    version = header.get("version")
    if type(version) is not int or version not in READ_VERSIONS:
        raise _Bad(
            f"ROM model file version {json.dumps(version)[:20]} is not supported "
            f"(this romkit reads versions {', '.join(map(str, READ_VERSIONS))})"
        )
    for key in ("swivel", "feasible"):
        if version == 1 and key in header:
            raise _Bad(f"header {key}: not part of a version 1 model file")
    return header
