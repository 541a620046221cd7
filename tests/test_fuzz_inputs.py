"""Seeded mutation fuzzing of every reader: BVH, ASF/AMC, scene files and ROM model files.

Each case mutates a small valid base (``tests/corpus/base``) with 1 to 3 random edits
(tokens replaced by hostile values, deleted or repeated, lines dropped, repeated or
swapped, bytes inserted, the file cut short, bits flipped) drawn from a seeded numpy
generator, so every run tries the same cases. Every case must give either a valid
result with finite numbers or romkit's own error naming the file; anything else is
collected and reported. Time and memory are checked only as a generous safety net.
"""

from __future__ import annotations

import io
import json
import resource
import sys
import time
import warnings
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO

from romkit.errors import MocapParseError
from romkit.io import read_bvh
from romkit.io.reader import read_motion
from romkit.rom import RomModel, RomModelFileError
from romkit.scene.model import SceneError, load_scene
from romkit.skeleton import forward_kinematics

CORPUS = REPO / "tests" / "corpus"
BASE = CORPUS / "base"
sys.path.insert(0, str(CORPUS))
import make_models  # noqa: E402

#: Cases per reader (3800 in all).
N_BVH, N_ASF, N_AMC, N_SCENE, N_MODEL = 1200, 500, 500, 1000, 600

HOSTILE = [
    b"", b"0", b"-0", b"1", b"-1", b"3", b"0.5", b"1e308", b"-1e308", b"1e400", b"1e-320",
    b"nan", b"inf", b"-inf", b"1e6", b"-1000000", b"36001", b"1e300", b"9" * 400, b"0x1f",
    b"1,5", b"true", b"null", b"~", b"[", b"]", b"{", b"}", b":", b"-", b"&a", b"*a", b"<<",
    b"!!python/name:os.system", b"!!binary", b"\xff\xfe", b"\x00", b"'", b'"', b"#", b"\t",
    b"MOTION", b"ROOT", b"JOINT", b"End", b"Site", b"OFFSET", b"CHANNELS", b"Frames:",
    b"Frame", b"Time:", b"begin", b"end", b":bonedata", b":hierarchy", b":root", b"root",
    b"length", b"dof", b"rx", b"tx", b"l", b"limits", b"(-inf", b"inf)", b":DEGREES",
    b":RADIANS", b"scan:", b"step:", b"objects:", b"units:", b"cm", b"mm",
]  # fmt: skip


def mutate(data: bytes, rng: np.random.Generator) -> bytes:
    """1 to 3 random edits of `data`."""
    for _ in range(int(rng.integers(1, 4))):
        lines = data.split(b"\n")
        op = int(rng.integers(9))
        i = int(rng.integers(len(lines)))
        toks = lines[i].split(b" ")
        t = int(rng.integers(len(toks)))
        if op <= 2:  # the commonest edit: a hostile token
            toks[t] = HOSTILE[int(rng.integers(len(HOSTILE)))]
        elif op == 3:
            del toks[t]
        elif op == 4:
            toks.insert(t, toks[t])
        elif op == 5:
            del lines[i]
        elif op == 6:
            lines.insert(i, lines[int(rng.integers(len(lines)))])
        elif op == 7:
            at = int(rng.integers(len(data) + 1))
            data = data[:at] + rng.bytes(int(rng.integers(1, 6))) + data[at:]
            continue
        else:
            data = data[: int(rng.integers(len(data) + 1))]
            continue
        if op <= 4:
            lines[i] = b" ".join(toks)
        data = b"\n".join(lines)
    return data


def run_fuzz(
    name: str,
    n: int,
    seed: int,
    make: Callable[[np.random.Generator], dict[str, bytes]],
    read: Callable[[dict[str, Path]], object],
    check: Callable[[object], None],
    errors: tuple[type[Exception], ...],
    tmp: Path,
) -> dict[str, int]:
    """Run `n` cases; collect every case that breaks the contract and fail on any."""
    rng = np.random.default_rng(seed)
    bad: list[str] = []
    counts = {"valid": 0, "error": 0}
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    for k in range(n):
        paths = {}
        for fname, data in make(rng).items():
            paths[fname] = tmp / f"{name}{k}" / fname
            paths[fname].parent.mkdir(exist_ok=True)
            paths[fname].write_bytes(data)
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                result = read(paths)
            check(result)
            counts["valid"] += 1
        except errors as exc:
            counts["error"] += 1
            if not any(str(p) in str(exc) for p in paths.values()):
                bad.append(f"case {k}: error without the file name: {exc}")
        except Exception as exc:  # the fuzzer reports every other exception
            bad.append(f"case {k}: {type(exc).__name__}: {str(exc)[:200]}")
        # Safety net, not a timing assertion: a case must not hang (10 s is > 100x normal).
        if time.perf_counter() - t0 > 10:
            bad.append(f"case {k}: took {time.perf_counter() - t0:.0f} s")
        for p in paths.values():
            p.unlink()
    grown = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - rss0
    assert grown < 2**20, f"{name}: peak memory grew by {grown} KiB"
    assert not bad, f"{len(bad)} of {n} {name} cases broke the contract:\n" + "\n".join(bad[:10])
    assert counts["valid"] > 0 and counts["error"] > n // 4, counts  # the fuzzer reaches both
    return counts


def _finite_motion(m) -> None:
    assert np.isfinite(m.frame_time) and m.frame_time > 0
    p = forward_kinematics(m).positions
    assert p.shape == (m.n_frames, m.n_joints, 3)
    assert np.isfinite(p).all()


@pytest.mark.parametrize(("which", "n", "seed"), [("asf", N_ASF, 2), ("amc", N_AMC, 3)])
def test_fuzz_asf_amc(tmp_path, which, n, seed):
    base = {"t.asf": (BASE / "base.asf").read_bytes(), "t.amc": (BASE / "base.amc").read_bytes()}

    def make(rng: np.random.Generator) -> dict[str, bytes]:
        return {**base, f"t.{which}": mutate(base[f"t.{which}"], rng)}

    run_fuzz(
        which, n, seed, make, lambda p: read_motion(p["t.asf"], p["t.amc"]), _finite_motion,
        (MocapParseError,), tmp_path,
    )  # fmt: skip


def _finite_scene(scene) -> None:
    # All numbers finite: the scene's data dumps as strict JSON.
    json.dumps(scene.to_dict(), allow_nan=False)
    assert np.isfinite(scene.grasp_point()[0]).all()


#: Readers of one file: base file, cases, seed, reader, check of a valid result, error type.
SINGLE = {
    "bvh": ("base.bvh", N_BVH, 1, read_bvh, _finite_motion, MocapParseError),
    "scene": ("base.yaml", N_SCENE, 4, load_scene, _finite_scene, SceneError),
}


@pytest.mark.parametrize("name", sorted(SINGLE))
def test_fuzz_single_file_reader(tmp_path, name):
    fname, n, seed, read, check, error = SINGLE[name]
    base = (BASE / fname).read_bytes()
    run_fuzz(
        name, n, seed, lambda rng: {fname: mutate(base, rng)}, lambda p: read(p[fname]),
        check, (error,), tmp_path,
    )  # fmt: skip


def _model_cases(base: bytes) -> Callable[[np.random.Generator], dict[str, bytes]]:
    with zipfile.ZipFile(io.BytesIO(base)) as zf:
        members = {i.filename: zf.read(i) for i in zf.infolist()}
    head = members["__header__.npy"]
    hlen = 10 + int.from_bytes(head[8:10], "little")
    names = sorted(members)

    def make(rng: np.random.Generator) -> dict[str, bytes]:
        kind = int(rng.integers(3))
        if kind == 0:  # flipped bits of the compressed file
            b = bytearray(base)
            for _ in range(int(rng.integers(1, 4))):
                b[int(rng.integers(len(b)))] ^= 1 << int(rng.integers(8))
            return {"m.npz": bytes(b)}
        out = dict(members)
        if kind == 1:  # an edited JSON header (tokens split on spaces)
            text = mutate(head[hlen:].rstrip(b" \n"), rng)
            out["__header__.npy"] = make_models._npy(np.frombuffer(text, dtype=np.uint8))
        else:  # edited bytes of one member (stored, so its CRC matches)
            k = names[int(rng.integers(len(names)))]
            b = bytearray(out[k])
            for _ in range(int(rng.integers(1, 4))):
                at = int(rng.integers(len(b)))
                b[at] = int(rng.integers(256)) if rng.random() < 0.7 else ord(b"9")
            out[k] = bytes(b) if rng.random() < 0.8 else bytes(b[: int(rng.integers(len(b)))])
        return {"m.npz": make_models._stored_zip(out)}

    return make


def _finite_model(m) -> None:
    rng = np.random.default_rng(0)
    d = m.densities(rng.uniform(-1.0, 1.5, (20, 7)))
    assert np.isfinite(d).all() and (d >= 0).all()
    if m.limits is not None:
        assert np.isfinite(m.limits.lower).all() and np.isfinite(m.limits.upper).all()


def test_fuzz_model(tmp_path):
    base = make_models.base_model_bytes()
    run_fuzz(
        "model", N_MODEL, 5, _model_cases(base), lambda p: RomModel.load(p["m.npz"]),
        _finite_model, (RomModelFileError,), tmp_path,
    )  # fmt: skip
