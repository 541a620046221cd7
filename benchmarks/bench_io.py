"""Benchmark BVH loading and forward kinematics: romkit against peer BVH readers.

For each take, this times in one run:

- the *floor*: the fastest parse of the MOTION block bytes (everything after the
  ``Frame Time:`` line), already in memory, into the values array: the faster of
  ``np.loadtxt``, the fastest text parse numpy has, and romkit's own word-arithmetic
  parser (``romkit.io.decimals.values_from_decimal_text``, which ``read_bvh`` uses), both
  shown; ``np.fromstring(block, sep=" ")``, slower, is shown beside them;
- romkit: ``read_bvh`` alone (parse), ``forward_kinematics`` alone on the loaded motion
  (FK), and ``forward_kinematics(read_bvh(path)).positions`` (load+FK); and the peak memory
  of load+FK (`tracemalloc`) over the size of the take's values array;
- the peer readers ``pybvh``, ``bvhio`` and ``bvh`` from PyPI, where installed: loading
  alone, and loading plus the world position of every joint at every frame through each
  peer's public API (see `PEER_FK_NOTES`).

Each figure is the minimum (and the median) over repeats after one warm-up call, with
`time.perf_counter`. Ratios are taken between figures measured in the same run. Each
peer's positions are checked against romkit's, at a few joints and frames, in file units.

Run from the repository root::

    pip install pybvh bvhio bvh
    python benchmarks/bench_io.py [--mocap DIR] [--json OUT] [--repeats N] [--profile]
"""

from __future__ import annotations

import argparse
import cProfile
import gc
import importlib
import importlib.metadata
import io
import json
import platform
import pstats
import re
import statistics
import sys
import time
import tracemalloc
import warnings
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from romkit.io import read_bvh
from romkit.io.atomic import atomic_write
from romkit.io.decimals import values_from_decimal_text
from romkit.skeleton import forward_kinematics

#: Default folder of the real takes, ``../shared/mocap`` from the repository root.
DEFAULT_MOCAP = Path(__file__).resolve().parents[1].parent / "shared" / "mocap"
#: The takes, relative to the mocap folder.
FILES = ("cmu/01_01.bvh", "optitrack/louise.bvh")
#: Peers as (PyPI distribution, import name).
PEERS = (("pybvh", "pybvh"), ("bvhio", "bvhio"), ("bvh", "bvh"))
INSTALL_HINT = "pip install pybvh bvhio bvh"
#: How each peer's joint world positions are obtained.
PEER_FK_NOTES = {
    "pybvh": "pybvh.read_bvh_file(path).joint_positions(): pybvh's own vectorised FK",
    "bvhio": "bvhio.readAsHierarchy(path); per frame root.loadPose(f) and "
    "joint.PositionWorld for each joint of root.layout(): bvhio's own FK (float32 glm)",
    "bvh": "bvh.Bvh(text) parses only: channel values gathered with "
    "frame_joint_channels(frame, joint, channels) for every frame and joint, then a "
    "numpy FK written here (scipy Rotation.from_euler, vectorised over frames)",
    "bvh[frames]": "bvh.Bvh(text) parses only: its public .frames token rows converted with "
    "np.array(frames, float), then the same numpy FK as the 'bvh' row",
}
FAST_REPEATS = 7
SLOW_REPEATS = 3
#: A warm-up call slower than this many seconds gets `SLOW_REPEATS` repeats.
SLOW_SECONDS = 1.0
#: romkit load+FK must be at least this many times faster than the fastest peer.
TARGET_SPEEDUP = 2.0
#: romkit loading must take at most this many times the floor.
TARGET_FLOOR_RATIO = 1.5
#: Peak memory of romkit's load+FK at most this many times the values array.
TARGET_MEMORY_RATIO = 4.0
#: Number of frames and of joints at which positions are compared.
CHECK_FRAMES = 5
CHECK_JOINTS = 6

_FRAME_TIME_RE = re.compile(rb"^[ \t]*frame[ \t]+time[ \t]*:[^\n]*\n", re.MULTILINE | re.IGNORECASE)


@dataclass
class Timing:
    """Seconds per call over the timed repeats."""

    min: float
    median: float
    repeats: int


@dataclass
class Positions:
    """World positions of joints over frames, as a tool returned them."""

    names: list[str]
    xyz: np.ndarray  # (n_frames, n_joints, 3)


@dataclass
class Tool:
    """One contender: how to load a take, and how to load it and compute FK.

    Attributes
    ----------
    name, version : str
    load : callable, path -> object
    load_fk : callable, path -> Positions, or None when the tool has no FK.
    note : str
        How the world positions are obtained.
    """

    name: str
    version: str
    load: Callable[[Path], object]
    load_fk: Callable[[Path], Positions] | None
    note: str


@dataclass
class Row:
    """Results of one tool on one take."""

    tool: str
    version: str
    load: Timing | None = None
    load_fk: Timing | None = None
    fk: Timing | None = None  # FK alone on the loaded take (romkit; peers: load+FK - load)
    ratio: float | None = None  # load+FK / romkit's load+FK
    floor_ratio: float | None = None  # load / floor (romkit only)
    max_abs_diff: float | None = None  # vs romkit, file units
    error: str | None = None
    warnings: list[str] = field(default_factory=list)


def time_call(fn: Callable[[], object], repeats: int | None = None) -> tuple[Timing, object, list]:
    """Time `fn` after one warm-up call.

    Parameters
    ----------
    fn : callable
        Called with no arguments.
    repeats : int, optional
        Timed calls; by default `FAST_REPEATS`, or `SLOW_REPEATS` when the warm-up took
        longer than `SLOW_SECONDS`.

    Returns
    -------
    timing : Timing
    result : object
        What the last call returned.
    warned : list of str
        Distinct warnings raised by the warm-up call.
    """
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        start = time.perf_counter()
        result = fn()
        warm = time.perf_counter() - start
    warned = sorted({f"{w.category.__name__}: {w.message}" for w in caught})
    n = repeats or (SLOW_REPEATS if warm > SLOW_SECONDS else FAST_REPEATS)
    times = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for _ in range(n):
            del result
            gc.collect()
            start = time.perf_counter()
            result = fn()
            times.append(time.perf_counter() - start)
    return Timing(min(times), statistics.median(times), n), result, warned


# --------------------------------------------------------------------------- floor
def motion_block(raw: bytes) -> bytes:
    """The bytes after the ``Frame Time:`` line of a BVH file."""
    m = _FRAME_TIME_RE.search(raw)
    if m is None:
        raise ValueError("no 'Frame Time:' line")
    return raw[m.end() :]


# -------------------------------------------------------------------------- romkit
def romkit_load_fk(path: Path) -> Positions:
    """romkit: read the take (metres, auto unit) and compute world joint positions.

    Positions only (``rotations=False``), which is what the peers' FK returns.
    """
    motion = read_bvh(path)
    pose = forward_kinematics(motion, rotations=False)
    return Positions(list(motion.skeleton.names), pose.positions)


def romkit_load_fk_rotations(path: Path) -> Positions:
    """romkit with every joint's world rotation too (the default of forward_kinematics)."""
    motion = read_bvh(path)
    return Positions(list(motion.skeleton.names), forward_kinematics(motion).positions)


def romkit_reference(path: Path) -> Positions:
    """romkit's world joint positions in file units, the reference for the check."""
    motion = read_bvh(path, scale=1.0)
    return Positions(list(motion.skeleton.names), forward_kinematics(motion).positions)


def romkit_tool() -> Tool:
    """romkit itself."""
    return Tool(
        "romkit",
        importlib.metadata.version("romkit"),
        read_bvh,
        romkit_load_fk,
        "read_bvh(path) then forward_kinematics(motion, rotations=False).positions",
    )


def romkit_rotations_tool() -> Tool:
    """romkit computing world rotations as well (not a peer: reported for reference)."""
    return Tool(
        "romkit+rot",
        importlib.metadata.version("romkit"),
        read_bvh,
        romkit_load_fk_rotations,
        "read_bvh(path) then forward_kinematics(motion) (positions and rotations)",
    )


# --------------------------------------------------------------------------- peers
def numpy_fk(
    parents: list[int], offsets: np.ndarray, channels: list[list[str]], values: np.ndarray
) -> np.ndarray:
    """Plain forward kinematics of BVH channel values, for peers that only parse.

    Parameters
    ----------
    parents : list of int
        Parent index of each joint, -1 for the root; parents come first.
    offsets : ndarray, shape (n_joints, 3)
    channels : list of list of str
        Channel names of each joint, in file order.
    values : ndarray, shape (n_frames, n_channels)
        One row per frame; angles in degrees.

    Returns
    -------
    ndarray, shape (n_frames, n_joints, 3)
        World joint positions in file units. A joint's rotation channels are intrinsic
        rotations in channel order; its position channels replace its OFFSET.
    """
    n_frames = values.shape[0]
    world_r: list[np.ndarray] = []
    world_p: list[np.ndarray] = []
    col = 0
    for j, chans in enumerate(channels):
        v = values[:, col : col + len(chans)]
        col += len(chans)
        local_t = np.broadcast_to(offsets[j], (n_frames, 3)).copy()
        axes, rot_cols = "", []
        for k, c in enumerate(chans):
            if c.lower().endswith("position"):
                local_t[:, "xyz".index(c[0].lower())] = v[:, k]
            else:
                axes += c[0].upper()
                rot_cols.append(k)
        if axes:
            local_r = Rotation.from_euler(axes, v[:, rot_cols], degrees=True).as_matrix()
        else:
            local_r = np.broadcast_to(np.eye(3), (n_frames, 3, 3))
        p = parents[j]
        if p < 0:
            world_r.append(local_r)
            world_p.append(local_t)
        else:
            world_p.append(world_p[p] + np.einsum("fij,fj->fi", world_r[p], local_t))
            world_r.append(world_r[p] @ local_r)
    return np.stack(world_p, axis=1)


def pybvh_tool(pybvh) -> Tool:
    """pybvh: its reader and its own `Bvh.joint_positions` FK."""

    def load_fk(path: Path) -> Positions:
        b = pybvh.read_bvh_file(path)
        return Positions(list(b.joint_names), b.joint_positions())

    return Tool("pybvh", "", pybvh.read_bvh_file, load_fk, PEER_FK_NOTES["pybvh"])


def bvhio_tool(bvhio) -> Tool:
    """bvhio: its transform hierarchy, posed frame by frame."""

    def load(path: Path):
        return bvhio.readAsHierarchy(str(path))

    def load_fk(path: Path) -> Positions:
        root = bvhio.readAsHierarchy(str(path))
        joints = [joint for joint, _, _ in root.layout()]
        n_frames = root.getKeyframeRange()[1] + 1
        xyz = np.empty((n_frames, len(joints), 3))
        for f in range(n_frames):
            root.loadPose(f, recursive=True)
            xyz[f] = [tuple(joint.PositionWorld) for joint in joints]
        return Positions([joint.Name for joint in joints], xyz)

    return Tool("bvhio", "", load, load_fk, PEER_FK_NOTES["bvhio"])


def bvh_tools(bvh) -> list[Tool]:
    """bvh (bvh.Bvh parses only): two ways to feed a numpy FK with its channel values."""

    def load(path: Path):
        with open(path) as fh:
            return bvh.Bvh(fh.read())

    def skeleton(mocap) -> tuple[list[str], list[int], np.ndarray, list[list[str]]]:
        names = mocap.get_joints_names()
        parents = [mocap.joint_parent_index(n) for n in names]
        offsets = np.array([mocap.joint_offset(n) for n in names], dtype=float)
        channels = [mocap.joint_channels(n) for n in names]
        return names, parents, offsets, channels

    def load_fk_per_frame(path: Path) -> Positions:
        mocap = load(path)
        names, parents, offsets, channels = skeleton(mocap)
        joints = list(zip(names, channels, strict=True))
        rows = []
        for f in range(mocap.nframes):
            rows.append([v for n, ch in joints for v in mocap.frame_joint_channels(f, n, ch)])
        values = np.array(rows, dtype=float)
        return Positions(names, numpy_fk(parents, offsets, channels, values))

    def load_fk_frames(path: Path) -> Positions:
        mocap = load(path)
        names, parents, offsets, channels = skeleton(mocap)
        values = np.array(mocap.frames, dtype=float)
        return Positions(names, numpy_fk(parents, offsets, channels, values))

    return [
        Tool("bvh", "", load, load_fk_per_frame, PEER_FK_NOTES["bvh"]),
        Tool("bvh[frames]", "", load, load_fk_frames, PEER_FK_NOTES["bvh[frames]"]),
    ]


_PEER_FACTORIES = {"pybvh": pybvh_tool, "bvhio": bvhio_tool, "bvh": bvh_tools}


def find_peers() -> tuple[list[Tool], dict[str, str]]:
    """Import the installed peers.

    Returns
    -------
    tools : list of Tool
    status : dict
        Peer distribution name -> its version, ``"not installed"`` or the import error.
    """
    tools: list[Tool] = []
    status: dict[str, str] = {}
    for dist, module in PEERS:
        try:
            version = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            status[dist] = "not installed"
            continue
        try:
            made = _PEER_FACTORIES[dist](importlib.import_module(module))
        except Exception as exc:  # a broken install is reported, not fatal
            status[dist] = f"import failed: {type(exc).__name__}: {exc}"
            continue
        status[dist] = version
        for tool in made if isinstance(made, list) else [made]:
            tool.version = version
            tools.append(tool)
    return tools, status


# ------------------------------------------------------------------------ measuring
def max_abs_diff(ref: Positions, got: Positions) -> float:
    """Largest coordinate difference at `CHECK_JOINTS` joints and `CHECK_FRAMES` frames.

    Joints are matched by name. Raises ValueError if the frame counts differ or a
    joint is missing.
    """
    if got.xyz.shape[0] != ref.xyz.shape[0]:
        raise ValueError(f"{got.xyz.shape[0]} frames, romkit has {ref.xyz.shape[0]}")
    n_frames, n_joints = ref.xyz.shape[:2]
    frames = np.unique(np.linspace(0, n_frames - 1, CHECK_FRAMES).round().astype(int))
    joints = np.unique(np.linspace(0, n_joints - 1, CHECK_JOINTS).round().astype(int))
    index = {name: k for k, name in enumerate(got.names)}
    missing = [ref.names[j] for j in joints if ref.names[j] not in index]
    if missing:
        raise ValueError(f"joints not found: {missing}")
    cols = [index[ref.names[j]] for j in joints]
    diff = got.xyz[np.ix_(frames, cols)] - ref.xyz[np.ix_(frames, joints)]
    return float(np.abs(diff).max())


def bench_tool(
    tool: Tool, path: Path, ref: Positions, repeats: int | None, check: bool = True
) -> Row:
    """Time one tool on one take and check its positions against `ref`."""
    row = Row(tool.name, tool.version)
    try:
        row.load, _, warned = time_call(lambda: tool.load(path), repeats)
        row.warnings += warned
        if tool.load_fk is not None:
            row.load_fk, got, warned = time_call(lambda: tool.load_fk(path), repeats)
            row.warnings += [w for w in warned if w not in row.warnings]
            if check:
                row.max_abs_diff = max_abs_diff(ref, got)
    except Exception as exc:  # a peer that cannot read a take is reported, not fatal
        row.error = f"{type(exc).__name__}: {exc}"
    return row


def bench_file(path: Path, peers: list[Tool], repeats: int | None) -> dict:
    """All measurements on one take.

    Returns
    -------
    dict
        ``frames``, ``joints``, ``bytes``, ``floor`` (Timing), ``loadtxt`` (Timing of
        ``np.loadtxt`` on the same block, for reference), ``rows`` (list of Row) and
        ``targets``.
    """
    raw = path.read_bytes()
    block = motion_block(raw)
    loadtxt, values, _ = time_call(lambda: np.loadtxt(io.BytesIO(block)), repeats)
    shape = values.shape  # romkit's parser is given the row count, as read_bvh gives it
    decimals, fast, _ = time_call(
        lambda: values_from_decimal_text(block, shape[1], rows=shape[0]), repeats
    )
    if fast is None or not np.array_equal(fast, values):
        raise RuntimeError(f"values_from_decimal_text differs from np.loadtxt on {path}")
    floor = min(loadtxt, decimals, key=lambda t: t.min)
    fromstring, _, _ = time_call(lambda: np.fromstring(block, sep=" "), repeats)
    ref = romkit_reference(path)
    n_frames, n_joints = ref.xyz.shape[:2]

    rk = bench_tool(romkit_tool(), path, ref, repeats, check=False)
    if rk.error:
        raise RuntimeError(f"romkit failed on {path}: {rk.error}")
    rk.ratio = 1.0
    rk.floor_ratio = rk.load.min / floor.min
    motion = read_bvh(path)
    rk.fk, _, _ = time_call(lambda: forward_kinematics(motion, rotations=False), repeats)
    memory = peak_memory_ratio(path, values.nbytes)
    rot = bench_tool(romkit_rotations_tool(), path, ref, repeats, check=False)
    rot.ratio = rot.load_fk.min / rk.load_fk.min
    rows = [rk, rot]
    for tool in peers:
        row = bench_tool(tool, path, ref, repeats)
        if row.load_fk is not None:
            row.ratio = row.load_fk.min / rk.load_fk.min
            if row.load is not None:
                fk = max(row.load_fk.min - row.load.min, 0.0)
                row.fk = Timing(fk, max(row.load_fk.median - row.load.median, 0.0), 0)
        rows.append(row)

    fk_peers = [r for r in rows[2:] if r.load_fk is not None]
    fastest = min(fk_peers, key=lambda r: r.load_fk.min) if fk_peers else None
    speedup = fastest.load_fk.min / rk.load_fk.min if fastest else None
    targets = {
        "speedup_vs_fastest_peer": {
            "fastest_peer": fastest.tool if fastest else None,
            "value": speedup,
            "target": TARGET_SPEEDUP,
            "pass": None if speedup is None else speedup >= TARGET_SPEEDUP,
        },
        "load_over_floor": {
            "value": rk.floor_ratio,
            "target": TARGET_FLOOR_RATIO,
            "pass": rk.floor_ratio <= TARGET_FLOOR_RATIO,
        },
        "peak_memory_over_values": {
            "value": memory,
            "target": TARGET_MEMORY_RATIO,
            "pass": memory <= TARGET_MEMORY_RATIO,
        },
    }
    return {
        "file": str(path),
        "frames": n_frames,
        "joints": n_joints,
        "bytes": len(raw),
        "floor_values": int(values.size),
        "floor": floor,
        "floor_tool": "decimals" if floor is decimals else "loadtxt",
        "loadtxt": loadtxt,
        "decimals": decimals,
        "fromstring": fromstring,
        "rows": rows,
        "targets": targets,
    }


def peak_memory_ratio(path: Path, values_nbytes: int) -> float:
    """Peak memory (`tracemalloc`) of romkit's load+FK over the values array's size."""
    gc.collect()
    tracemalloc.start()
    try:
        romkit_load_fk(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    return peak / values_nbytes


def profile_romkit(path: Path, calls: int = 5, top: int = 15) -> str:
    """cProfile of romkit's load+FK of `path` over `calls` calls, `top` functions by own time."""
    romkit_load_fk(path)  # warm-up
    prof = cProfile.Profile()
    for _ in range(calls):
        prof.runcall(romkit_load_fk, path)
    out = io.StringIO()
    print(f"  cProfile of romkit load+FK, {calls} calls (totals over the calls):", file=out)
    pstats.Stats(prof, stream=out).sort_stats("tottime").print_stats(top)
    return out.getvalue().rstrip()


# ------------------------------------------------------------------------ reporting
def _fmt_timing(t: Timing | None) -> str:
    return "n/a" if t is None else f"{t.min:9.4f} ({t.median:.4f})"


def _fmt_ratio(x: float | None) -> str:
    return "" if x is None else f"{x:.2f}x"


def _fmt_diff(x: float | None) -> str:
    return "" if x is None else f"{x:.2e}"


def _pass(flag: bool | None) -> str:
    return "n/a" if flag is None else ("PASS" if flag else "FAIL")


def format_file(result: dict, label: str) -> str:
    """The table of one take."""
    lines = [
        f"{label}: {result['frames']} frames, {result['joints']} joints, "
        f"{result['bytes'] / 1e6:.2f} MB, {result['floor_values']} values",
        f"  {'tool':<12} {'version':<8} {'load s min (med)':>20} {'FK s min':>9}"
        f" {'load+FK s min (med)':>22}"
        f" {'vs romkit':>9} {'load/floor':>10} {'max|d| file u.':>14} {'reps':>5}",
    ]
    fl = result["floor"]
    for name, what, key in (
        ("loadtxt", "numpy", "loadtxt"),
        ("decimals", "romkit", "decimals"),
        ("fromstring", "numpy", "fromstring"),
    ):
        t = result[key]
        label = f"{name}{'*' if key == result['floor_tool'] else ''}"  # * the floor
        lines.append(
            f"  {label:<12} {what:<8} {_fmt_timing(t):>20} {'':>9} {'':>22} {'':>9}"
            f" {_fmt_ratio(t.min / fl.min):>10} {'':>14} {t.repeats:>5}"
        )
    for r in result["rows"]:
        if r.error and r.load is None:
            lines.append(f"  {r.tool:<12} {r.version:<8} failed: {r.error}")
            continue
        diff = "ref" if r.tool == "romkit" else _fmt_diff(r.max_abs_diff)
        reps = "/".join(str(t.repeats) for t in (r.load, r.load_fk) if t is not None)
        fk = "" if r.fk is None else f"{r.fk.min:9.4f}"
        lines.append(
            f"  {r.tool:<12} {r.version:<8} {_fmt_timing(r.load):>20} {fk:>9}"
            f" {_fmt_timing(r.load_fk):>22}"
            f" {_fmt_ratio(r.ratio):>9} {_fmt_ratio(r.floor_ratio):>10} {diff:>14} {reps:>5}"
        )
        if r.error:
            lines.append(f"  {'':<12} error: {r.error}")
    sp = result["targets"]["speedup_vs_fastest_peer"]
    fr = result["targets"]["load_over_floor"]
    if sp["value"] is None:
        lines.append(f"  target: romkit load+FK >= {TARGET_SPEEDUP:g}x faster than any peer: n/a")
    else:
        lines.append(
            f"  target: romkit load+FK >= {TARGET_SPEEDUP:g}x faster than the fastest peer "
            f"({sp['fastest_peer']}): {sp['value']:.2f}x  {_pass(sp['pass'])}"
        )
    lines.append(
        f"  target: romkit load <= {TARGET_FLOOR_RATIO:g}x the floor ({result['floor_tool']}): "
        f"{fr['value']:.2f}x  {_pass(fr['pass'])}"
    )
    mr = result["targets"]["peak_memory_over_values"]
    lines.append(
        f"  target: peak memory of romkit load+FK <= {TARGET_MEMORY_RATIO:g}x the values array "
        f"({result['floor_values'] * 8 / 1e6:.1f} MB): {mr['value']:.2f}x  {_pass(mr['pass'])}"
    )
    lines.append("  (FK of a peer: its load+FK minus its load)")
    return "\n".join(lines)


def _jsonable(obj):
    if isinstance(obj, (Timing, Row)):
        return asdict(obj)
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def write_json(path: Path, payload: dict) -> None:
    """Write `payload` to `path` atomically (a temporary file, then a rename)."""
    with atomic_write(path) as fh:
        json.dump(payload, fh, indent=2, default=_jsonable, allow_nan=False)
        fh.write("\n")


# ------------------------------------------------------------------------------ main
def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """Command-line options."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--mocap",
        type=Path,
        default=DEFAULT_MOCAP,
        help=f"folder holding {' and '.join(FILES)} (default: {DEFAULT_MOCAP})",
    )
    parser.add_argument("--json", type=Path, metavar="OUT", help="also write the results here")
    parser.add_argument(
        "--repeats",
        type=int,
        help=f"timed calls per measurement (default {FAST_REPEATS}, or {SLOW_REPEATS} "
        f"when one call takes over {SLOW_SECONDS:g} s); at least 3",
    )
    parser.add_argument(
        "--profile", action="store_true", help="print a cProfile of romkit's load+FK per take"
    )
    args = parser.parse_args(argv)
    if args.repeats is not None and args.repeats < 3:
        parser.error("--repeats must be at least 3")
    return args


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; returns the exit status."""
    args = parse_args(argv)
    peers, status = find_peers()
    print(f"python {platform.python_version()}, numpy {np.__version__}, {platform.platform()}")
    print(f"romkit {importlib.metadata.version('romkit')}")
    for dist, state in status.items():
        print(f"peer {dist}: {state}")
    if any(state == "not installed" for state in status.values()):
        print(f"  missing peers are skipped; to install them: {INSTALL_HINT}")
    print("How the world positions are obtained:")
    print(f"  {'romkit':<12} {romkit_tool().note}")
    for tool in peers:
        print(f"  {tool.name:<12} {tool.note}")
    print("Times: seconds, minimum (median) over repeats after a warm-up; ratios from this run.")

    results = []
    for rel in FILES:
        path = args.mocap / rel
        if not path.is_file():
            print(f"\n{rel}: missing ({path}); skipped", file=sys.stderr)
            continue
        result = bench_file(path, peers, args.repeats)
        results.append(result)
        print()
        print(format_file(result, rel))
        for r in result["rows"]:
            for w in r.warnings:
                print(f"  note: {r.tool} warned: {w}")
        if args.profile:
            print(profile_romkit(path))
    if not results:
        print(f"no takes found under {args.mocap}", file=sys.stderr)
        return 2

    if args.json:
        write_json(
            args.json,
            {
                "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
                "python": platform.python_version(),
                "numpy": np.__version__,
                "platform": platform.platform(),
                "romkit": importlib.metadata.version("romkit"),
                "peers": status,
                "fk_notes": {"romkit": romkit_tool().note, **PEER_FK_NOTES},
                "targets": {
                    "speedup": TARGET_SPEEDUP,
                    "load_over_floor": TARGET_FLOOR_RATIO,
                    "peak_memory_over_values": TARGET_MEMORY_RATIO,
                },
                "files": results,
            },
        )
        print(f"\nwrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
