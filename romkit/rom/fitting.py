"""Fitting a `RomModel` on many takes: a map over files, then a reduce.

Each take is read and turned into per-joint binned statistics and arm angles on
its own (in a worker process with ``jobs > 1``, or on any `concurrent.futures.Executor`);
statistics are additive, so the model is fitted once on their sum, its joints' densities
and angles' limits again as independent tasks on the same workers.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Callable, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from romkit.dofs import ARM_DOF_NAMES
from romkit.errors import MocapParseError, RomkitWarning
from romkit.rom.dataset import samples_from_file
from romkit.rom.density_fit import quat_stats
from romkit.rom.features import ARM_JOINTS, DISTAL_AXIS
from romkit.rom.grid import SwingTwistStats
from romkit.rom.model import RomModel

__all__ = [
    "FIT_GRID",
    "MIN_FIT_SAMPLES",
    "FitResult",
    "StaticTakeWarning",
    "TakeStats",
    "dask_executor",
    "fit_takes",
    "take_stats",
]

#: (n_theta, n_phi, n_tau) of the density tables `romkit fit` builds: 2 x 2 x 3
#: degrees cells, about 4 MB of table per joint.
FIT_GRID = (90, 180, 60)


class StaticTakeWarning(RomkitWarning):
    """Some arm angles barely move in the takes fitted."""


@dataclass
class TakeStats:
    """What one take contributes: per-joint statistics, arm angles, provenance."""

    path: str
    stats: dict[str, SwingTwistStats]
    angles: np.ndarray
    source: dict
    notes: list[str] = field(default_factory=list)
    swivel: tuple[np.ndarray, np.ndarray] | None = None


def take_stats(
    path: str | os.PathLike,
    sides: tuple[str, ...] = ("left", "right"),
    *,
    strict: bool = False,
    grid: tuple[int, int, int] = FIT_GRID,
    joints: tuple[str, ...] = ARM_JOINTS,
    rig=None,
    swivel: bool = True,
) -> TakeStats:
    """The map step for one file (runs in a worker process).

    `joints` names arm roles (`ARM_JOINTS`) and/or skeleton joints; `rig` is a rig
    mapping (file) for every take (docs/rigs.md); with `swivel` (and all three arm
    roles fitted) the swivel density's training data is gathered too.
    """
    extra = tuple(j for j in joints if j not in ARM_JOINTS)
    want_swivel = swivel and all(j in joints for j in ARM_JOINTS)
    s = samples_from_file(
        path, sides, strict=strict, extra_joints=extra, rig=rig, swivel=want_swivel
    )
    stats = {}
    for j in joints:
        q = s.joints.get(j)
        if q is None or not len(q):
            continue
        axis = s.axes.get(j, DISTAL_AXIS)
        # `SwingTwistDensity(axis=axis, grid=grid, keep_samples=False).accumulate(q)`,
        # without the estimator (whose scikit-learn import costs about a second)
        stats[j] = quat_stats(q, axis, grid=grid, keep_samples=False)
    return TakeStats(os.fspath(path), stats, s.angles, s.sources[0], s.notes, s.swivel)


@dataclass
class FitResult:
    """A fit's outcome: the model (None if nothing could be fitted) and what happened."""

    model: RomModel | None
    takes: list[TakeStats]
    skipped: list[tuple[str, str]]
    notes: list[str]


def _map(
    paths: Sequence[str],
    sides: Sequence[tuple[str, ...]],
    strict: bool,
    grid: tuple[int, int, int],
    executor: Executor | None,
    progress: Callable[[TakeStats | None, int], None] | None,
    skip_bad: bool,
    joints: tuple[str, ...],
    rig=None,
    swivel: bool = True,
) -> tuple[list[TakeStats], list[tuple[str, str]]]:
    done, skipped = [], []

    def handle(path: str, get) -> None:
        try:
            ts = get()
        except (OSError, MocapParseError, ValueError) as exc:
            if not skip_bad:
                raise
            skipped.append((path, str(exc)))
            ts = None
        else:
            done.append(ts)
        if progress is not None:
            progress(ts, 1)

    if executor is None:
        for p, sd in zip(paths, sides, strict=True):
            handle(
                p,
                lambda p=p, sd=sd: take_stats(
                    p, sd, strict=strict, grid=grid, joints=joints, rig=rig, swivel=swivel
                ),
            )
        return done, skipped
    futures = [
        (
            p,
            executor.submit(
                take_stats, p, sd, strict=strict, grid=grid, joints=joints, rig=rig, swivel=swivel
            ),
        )
        for p, sd in zip(paths, sides, strict=True)
    ]
    try:
        for p, f in futures:
            handle(p, f.result)
    except BaseException:
        for _, f in futures:
            f.cancel()
        raise
    return done, skipped


#: Fewest frames (pooled over takes and arms) a fit accepts.
MIN_FIT_SAMPLES = 10
#: An angle whose pooled range is narrower than this (radians, 1 degree) is static.
STATIC_RANGE = np.radians(1.0)


def _check_fittable(stats: dict[str, SwingTwistStats], angles: np.ndarray, takes: list) -> None:
    """Refuse takes too short or too static to fit; warn on each static arm angle.

    An angle is static when it moves by less than `STATIC_RANGE` within every arm of
    every take (the two arms of one still take differ, but neither moves).
    """
    paths = [t.path for t in takes]
    named = ", ".join(paths[:3]) + (f" and {len(paths) - 3} more" if len(paths) > 3 else "")
    n = min(round(st.total_weight) for st in stats.values())
    if angles.shape[0]:
        n = min(n, angles.shape[0])
    if n < MIN_FIT_SAMPLES:
        raise ValueError(
            f"{named}: too short to fit: {n} frames (pooled over takes and arms); a fit "
            f"needs at least {MIN_FIT_SAMPLES}"
        )
    if not angles.shape[0]:
        return
    span = np.zeros(angles.shape[1])
    for t in takes:
        used = [int(k) for k in t.source.get("used", {}).values()]
        if sum(used) != t.angles.shape[0]:
            used = [t.angles.shape[0]]
        for block in np.split(t.angles, np.cumsum(used)[:-1]):
            if block.shape[0]:
                span = np.maximum(span, np.ptp(block, axis=0))
    static = [name for name, r in zip(ARM_DOF_NAMES, span, strict=True) if not r >= STATIC_RANGE]
    if len(static) == len(ARM_DOF_NAMES):
        raise ValueError(
            f"{named}: too static to fit: no arm angle moves by 1 degree or more "
            f"over {angles.shape[0]} frames (pooled over takes and arms)"
        )
    if static:
        verb = "moves" if len(static) == 1 else "move"
        warnings.warn(
            f"{named}: {', '.join(static)} {verb} by less than 1 degree; the learnt limits "
            f"of a still angle are those of the pose it holds",
            StaticTakeWarning,
            stacklevel=3,
        )


def dask_executor(address: str):
    """A client of the dask.distributed scheduler at `address` and its `Executor`.

    Needs the optional ``[dask]`` extra (``pip install romkit[dask]``); close the client
    when done.

    Parameters
    ----------
    address : str
        The scheduler's address (``romkit fit --scheduler``), e.g.
        ``"tcp://10.0.0.5:8786"``.

    Returns
    -------
    client : dask.distributed.Client
    executor : concurrent.futures.Executor
        ``client.get_executor()``, for `fit_takes`.

    Raises
    ------
    ValueError
        If dask.distributed is not installed, or the scheduler cannot be reached.
    """
    try:
        from dask.distributed import Client
    except ImportError:
        raise ValueError("--scheduler needs dask.distributed: pip install 'romkit[dask]'") from None
    try:
        client = Client(address, timeout=30)
    except (OSError, TimeoutError) as exc:
        raise ValueError(f"cannot reach the dask scheduler at {address!r}: {exc}") from None
    return client, client.get_executor()


def fit_swivel_density(takes: list[TakeStats], random_state: int | None = 0):
    """The takes' pose-conditioned swivel density, or None with too few frames."""
    from romkit.rom.conditional import SwivelDensity

    parts = [(i, t.swivel) for i, t in enumerate(takes) if t.swivel is not None]
    if not parts or sum(p[1][1].size for p in parts) < MIN_FIT_SAMPLES:
        return None
    X = np.concatenate([p[1][0] for p in parts])
    y = np.concatenate([p[1][1] for p in parts])
    groups = np.concatenate([np.full(p[1][1].size, p[0]) for p in parts])
    return SwivelDensity(random_state=random_state).fit(X, y, groups=groups)


def fit_takes(
    paths: Sequence[str | os.PathLike],
    *,
    sides: tuple[str, ...] = ("left", "right"),
    sides_per_take: Sequence[tuple[str, ...]] | None = None,
    strict: bool = False,
    skip_bad: bool = False,
    jobs: int = 1,
    executor: Executor | None = None,
    limits: bool = True,
    limit_samples: int | None = None,
    limit_params: dict | None = None,
    grid: tuple[int, int, int] = FIT_GRID,
    joints: Sequence[str] = ARM_JOINTS,
    progress: Callable[[TakeStats | None, int], None] | None = None,
    stage_progress: Callable[[str, int, int], None] | None = None,
    random_state: int | None = 0,
    rig=None,
    swivel: bool = True,
) -> FitResult:
    """Fit a ROM model on takes (BVH, or AMC beside its ASF).

    Parameters
    ----------
    paths : sequence of path
    sides : tuple of str
        Arms used from each take.
    sides_per_take : sequence of tuple of str, optional
        The arms of each take, overriding `sides` (e.g. to leave out an idle arm).
    strict : bool
        Frame-count mismatches are errors.
    skip_bad : bool
        Go on when a file cannot be read, listing it in ``skipped``; by default the
        first bad file raises and nothing is fitted.
    jobs : int
        Worker processes (a `ProcessPoolExecutor`) for the map step, the joints'
        densities and the 7 angles' limits, when `executor` is not given.
    executor : concurrent.futures.Executor, optional
        Runs the same tasks instead (e.g. a dask.distributed ``Client.get_executor()``);
        not shut down here. The model does not depend on it (the tasks are seeded).
        The merge of the per-take statistics (an addition per take) runs here.
    limits : bool
        Also learn the arm's angle limits (importance sampling, emcee as fallback).
    limit_samples : int or None
        Samples per angle for the limit fit (a seeded subset); None (default): all,
        which costs no more (the likelihood runs on binned statistics).
    limit_params : dict, optional
        More settings of the limit estimator (e.g. ``{"n_steps": 3000}``).
    grid : tuple of int
        Density table resolution.
    joints : sequence of str
        What to fit: the arm roles ``"shoulder"``, ``"elbow"``, ``"wrist"`` (in
        anatomical frames, both arms pooled) and/or skeleton joint names (their
        local rotation relative to the rest pose; the name must exist in every take).
    progress : callable, optional
        Called as ``progress(take_stats_or_None, 1)`` after each file.
    stage_progress : callable, optional
        Called as ``stage_progress(stage, done, total)`` in the reduce: ``"densities"``
        after each joint, ``"limits"`` after each angle.
    rig : RigMapping or path, optional
        A rig mapping file for every take (docs/rigs.md); arms detected by default.
    swivel : bool
        Also fit the pose-conditioned swivel density (`romkit.rom.conditional`) when the
        arm joints are fitted, the takes being its held-out folds, and the learnt
        feasibility box of the fitted angles (`data_limits`, the model's ``feasible``).

    Raises
    ------
    MocapParseError, OSError
        For the first unreadable file, unless `skip_bad`.
    ValueError
        If no take has an arm to fit.
    """
    spaths = [os.fspath(p) for p in paths]
    per_take = [tuple(sd) for sd in sides_per_take] if sides_per_take else [sides] * len(spaths)
    if len(per_take) != len(spaths):
        raise ValueError(f"Expected sides for each of the {len(spaths)} takes, got {len(per_take)}")
    if executor is None and jobs > 1:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            return fit_takes(
                spaths, sides=sides, sides_per_take=per_take, strict=strict, skip_bad=skip_bad,
                executor=pool, limits=limits, limit_samples=limit_samples,
                limit_params=limit_params, grid=grid, joints=joints, progress=progress,
                stage_progress=stage_progress, random_state=random_state, rig=rig,
                swivel=swivel,
            )  # fmt: skip
    takes, skipped = _map(
        spaths, per_take, strict, grid, executor, progress, skip_bad, tuple(joints), rig, swivel
    )
    notes = [n for t in takes for n in t.notes]
    stats: dict[str, SwingTwistStats] = {}
    for t in takes:
        for j, st in t.stats.items():
            stats[j] = st if j not in stats else stats[j] + st
    if not stats:
        raise ValueError(f"Nothing to fit: no take had samples of {list(joints)}")
    angles = np.concatenate([t.angles for t in takes]) if takes else np.zeros((0, 7))
    _check_fittable(stats, angles, takes)
    provenance = {
        "takes": [t.source for t in takes],
        "n_samples": int(angles.shape[0]),
        "sides": list(sides),
        "skipped": [{"path": p, "error": e} for p, e in skipped],
        "notes": notes,
    }
    model = RomModel.fit(
        stats,
        angles if limits else None,
        provenance=provenance,
        limit_samples=limit_samples,
        limit_params=limit_params,
        random_state=random_state,
        executor=executor,
        progress=stage_progress,
        grid=grid,
    )
    if swivel:
        model.swivel = fit_swivel_density(takes, random_state)
        if model.swivel is not None and angles.shape[0] >= MIN_FIT_SAMPLES:
            from romkit.rom.conditional import data_limits

            model.feasible = data_limits(angles)
    return FitResult(model, takes, skipped, notes)
