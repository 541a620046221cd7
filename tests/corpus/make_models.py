"""Malformed ROM model files for the regression corpus (binary, so generated, not committed).

`base_model_bytes` is a tiny valid model (one joint on a 2 x 4 x 4 grid, the shipped
model's learnt limits); `malformed_models` derives every case of the corpus from it;
`zip_bomb` writes the two zip bombs (about 4 MB inflating to about 4 GB). Run as a
script to write them all into a directory::

    python tests/corpus/make_models.py OUT_DIR
"""

from __future__ import annotations

import io
import json
import struct
import sys
import tempfile
import zipfile
import zlib
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from romkit.rom import RomModel
from romkit.rom.density import SwingTwistDensity


def base_model() -> RomModel:
    """A tiny valid model: one joint, a 2 x 4 x 4 grid, the shipped learnt limits."""
    rng = np.random.default_rng(0)
    q = Rotation.from_rotvec(rng.normal(0.0, 0.5, (200, 3))).as_quat()
    d = SwingTwistDensity(axis=(0, -1, 0), bandwidth=20.0, twist_bandwidth=5.0, grid=(2, 4, 4))
    return RomModel({"shoulder": d.fit(q)}, RomModel.default().limits, {"note": "corpus"})


def base_model_bytes() -> bytes:
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "base.npz"
        base_model().save(p)
        return p.read_bytes()


def _members(data: bytes) -> dict[str, np.ndarray]:
    with np.load(io.BytesIO(data), allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def _header(arrays: dict) -> dict:
    return json.loads(arrays["__header__"].tobytes().decode())


def _npz(arrays: dict, header: dict | str | bytes | None = None) -> bytes:
    out = dict(arrays)
    if header is not None:
        raw = header if isinstance(header, bytes) else None
        if raw is None:
            raw = (header if isinstance(header, str) else json.dumps(header)).encode()
        out["__header__"] = np.frombuffer(raw, dtype=np.uint8)
    buf = io.BytesIO()
    np.savez_compressed(buf, **out)
    return buf.getvalue()


def _with_header(base: bytes, edit) -> bytes:
    arrays = _members(base)
    head = _header(arrays)
    edit(head)
    return _npz(arrays, head)


def _with_array(base: bytes, name: str, value) -> bytes:
    arrays = _members(base)
    if value is None:
        del arrays[name]
    else:
        arrays[name] = value
    return _npz(arrays)


def _set(path: str, value):
    def edit(head: dict) -> None:
        *keys, last = path.split(".")
        d = head
        for k in keys:
            d = d[k]
        d[last] = value

    return edit


def _patch_member(data: bytes, name: str, **fields: int) -> bytes:
    """Overwrite fields of a member's local and central zip headers."""
    b = bytearray(data)
    local = {"method": 8, "crc": 14, "csize": 18, "usize": 22, "flags": 6}
    central = {"method": 10, "crc": 16, "csize": 20, "usize": 24, "flags": 8}
    for sig, offs, name_at in ((b"PK\x03\x04", local, 30), (b"PK\x01\x02", central, 46)):
        at = 0
        while True:
            at = b.find(sig, at)
            if at < 0:
                break
            if b[at + name_at : at + name_at + len(name)] == name.encode():
                for k, v in fields.items():
                    size = 2 if k in ("method", "flags") else 4
                    b[at + offs[k] : at + offs[k] + size] = v.to_bytes(size, "little")
            at += 4
    return bytes(b)


def _stored_zip(members: dict[str, bytes]) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_STORED) as zf:
        for k, v in members.items():
            zf.writestr(k, v)
    return buf.getvalue()


def _npy(arr: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.lib.format.write_array(buf, arr, allow_pickle=False)
    return buf.getvalue()


def _npy_header_only(descr: str, shape: tuple) -> bytes:
    """A .npy header declaring `shape` (no data)."""
    text = f"{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}"
    text += " " * (63 - (len(text) + 10) % 64) + "\n"
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(text)) + text.encode("latin-1")


def zip_bomb(base: bytes, honest: bool) -> bytes:
    """About 4 MB of deflated zeros (about 4 GB inflated) as the table of `base`'s joint.

    ``honest``: the zip directory declares the inflated size; otherwise it declares the
    size of the table the header implies and the stream runs on past it.
    """
    arrays = _members(base)
    head_npy = _npy_header_only("<f4", arrays["shoulder/table"].shape)
    chunk = bytes(1 << 20)
    c = zlib.compressobj(9, zlib.DEFLATED, -15)
    first = c.compress(head_npy + chunk) + c.flush(zlib.Z_FULL_FLUSH)
    seg = c.compress(chunk) + c.flush(zlib.Z_FULL_FLUSH)
    n = 3800
    stream = first + seg * (n - 1) + c.flush(zlib.Z_FINISH)
    others = {f"{k}.npy": _npy(v) for k, v in arrays.items() if k != "shoulder/table"}
    data = _stored_zip({**others, "shoulder/table.npy": stream})
    usize = len(head_npy) + n * len(chunk) if honest else len(_npy(arrays["shoulder/table"]))
    return _patch_member(data, "shoulder/table.npy", method=8, usize=usize)


def malformed_models(base: bytes) -> dict[str, bytes]:
    """Every malformed model of the corpus, by name (all small)."""
    arrays = _members(base)
    table = arrays["shoulder/table"]
    n_lim = arrays["limits/lower"].shape[0]
    deep = "[" * 100_000 + "]" * 100_000
    head = _header(arrays)
    text = json.dumps(head)
    out = {
        "empty": b"",
        "not_zip": b"this is a text file, not a model\n",
        "npy_not_npz": _npy(np.arange(3.0)),
        "truncated": base[: len(base) // 2],
        "no_header": _npz({"x": np.arange(3)}),
        "version_true": _with_header(base, _set("version", True)),
        "version_string": _with_header(base, _set("version", "1")),
        "version_float": _with_header(base, _set("version", 1.0)),
        "version_99": _with_header(base, _set("version", 99)),
        "version_huge_int": _npz(
            arrays, text.replace(f'"version": {head["version"]}', '"version": 1' + "0" * 5000)
        ),
        "format_other": _with_header(base, _set("format", "numpy")),
        "header_not_utf8": _npz(arrays, b"\xff\xfe{" * 10),
        "header_not_json": _npz(arrays, "{not json"),
        "header_list": _npz(arrays, "[1, 2, 3]"),
        "header_deep": _npz(arrays, text[:-1] + ', "deep": ' + deep + "}"),
        "header_nan": _npz(arrays, text.replace('"bandwidth_": ', '"bandwidth_": NaN, "x": ')),
        "header_1e400": _npz(arrays, text.replace('"bandwidth_": ', '"bandwidth_": 1e400, "x": ')),
        "header_2d": _with_array(base, "__header__", arrays["__header__"][None, :]),
        "joints_empty": _with_header(base, _set("joints", {})),
        "joints_list": _with_header(base, _set("joints", [])),
        "grid_huge": _with_header(base, _set("joints.shoulder.grid", [100000, 100000, 100000])),
        "grid_bool": _with_header(base, _set("joints.shoulder.grid", [True, 4, 4])),
        "grid_odd_phi": _with_header(base, _set("joints.shoulder.grid", [2, 5, 4])),
        "kind_other": _with_header(base, _set("joints.shoulder.kind", "KDE")),
        "axis_zero": _with_header(base, _set("joints.shoulder.axis", [0, 0, 0])),
        "bandwidth_negative": _with_header(base, _set("joints.shoulder.bandwidth_", -1.0)),
        "cv_string": _with_header(base, _set("joints.shoulder.cv", "5")),
        "limits_names_short": _with_header(base, _set("limits.names", ["a", "b"])),
        "limits_not_mapping": _with_header(base, _set("limits", "learnt")),
        "table_all_nan": _with_array(base, "shoulder/table", np.full_like(table, np.nan)),
        "table_one_nan": _with_array(
            base, "shoulder/table", np.where(table == table.max(), np.nan, table)
        ),
        "table_posinf": _with_array(base, "shoulder/table", np.full_like(table, np.inf)),
        "table_all_neginf": _with_array(base, "shoulder/table", np.full_like(table, -np.inf)),
        "table_shape": _with_array(base, "shoulder/table", table[:-1]),
        "table_int": _with_array(base, "shoulder/table", table.astype(np.int32)),
        "table_complex": _with_array(base, "shoulder/table", table.astype(np.complex64)),
        "table_missing": _with_array(base, "shoulder/table", None),
        "table_object": _stored_zip(
            {
                **{f"{k}.npy": _npy(v) for k, v in arrays.items() if k != "shoulder/table"},
                "shoulder/table.npy": _npy_header_only("|O", table.shape) + b"\x80\x04N.",
            }
        ),
        "frame_not_rotation": _with_array(base, "shoulder/frame", 2.0 * np.eye(3)),
        "frame_nan": _with_array(base, "shoulder/frame", np.full((3, 3), np.nan)),
        "cv_nan": _with_array(base, "shoulder/cv_scores", np.array([np.nan])),
        "limits_lower_nan": _with_array(base, "limits/lower", np.full(n_lim, np.nan)),
        "limits_lower_shape": _with_array(base, "limits/lower", np.zeros(n_lim + 1)),
        "limits_outlier_share_2": _with_array(base, "limits/outlier_share", np.full(n_lim, 2.0)),
        "limits_missing": _with_array(base, "limits/upper", None),
        "extra_member": _with_array(base, "shoulder/stats.counts", np.zeros(3)),
        "huge_declared_npy": _stored_zip(
            {
                **{f"{k}.npy": _npy(v) for k, v in arrays.items() if k != "shoulder/table"},
                "shoulder/table.npy": _npy_header_only("<f4", (10**6, 10**6, 10**6)),
            }
        ),
        "huge_declared_zip": _patch_member(base, "shoulder/table.npy", usize=4_000_000_000),
        "encrypted_flag": _patch_member(base, "shoulder/table.npy", flags=1),
        "method_bzip2": _patch_member(base, "shoulder/table.npy", method=12),
        "method_unknown": _patch_member(base, "shoulder/table.npy", method=99),
        "crc_wrong": _patch_member(base, "shoulder/table.npy", crc=0),
        "many_members": base[:-12] + struct.pack("<HH", 65535, 65535) + base[-8:],
    }
    # One flipped bit in the middle of the deflated table data.
    b = bytearray(base)
    at = b.find(b"shoulder/table.npy") + len("shoulder/table.npy") + 20
    b[at] ^= 0x10
    out["bitflip_table"] = bytes(b)
    return out


def main(argv: list[str]) -> None:
    out = Path(argv[0])
    out.mkdir(parents=True, exist_ok=True)
    base = base_model_bytes()
    (out / "valid.npz").write_bytes(base)
    for name, data in malformed_models(base).items():
        (out / f"{name}.npz").write_bytes(data)
    for honest in (True, False):
        (out / f"zip_bomb_{'declared' if honest else 'lying'}.npz").write_bytes(
            zip_bomb(base, honest)
        )


if __name__ == "__main__":
    main(sys.argv[1:])
