"""`RomModel`: the learnt range of motion of the arm, saved and loaded as one file.

A model holds a `SwingTwistDensity` per arm joint (shoulder, elbow, wrist, in the side
frames of `romkit.rom.features`) and, optionally, the arm's learnt angle limits
(`LearntLimits`). It answers `pdf(joint, rotations)` and, for eq. 5 of the naturalness
cost, the per-joint densities of arm postures `densities(v)`.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from concurrent.futures import Executor
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from romkit import __version__
from romkit.arm.joint_limits import JointLimits
from romkit.rom.conditional import SwivelDensity
from romkit.rom.density_state import state_of_density
from romkit.rom.features import ARM_JOINTS, arm_joint_quaternions_from_angles
from romkit.rom.grid import SwingTwistStats
from romkit.rom.limits_result import LearntLimits
from romkit.rom.modelfile import CONVENTIONS, RomModelFileError, read_model_file, write_model_file
from romkit.rom.table import SwingTwistTable

if TYPE_CHECKING:
    from romkit.rom.density import SwingTwistDensity
    from romkit.rom.density_fit import FittedTable

__all__ = ["DEFAULT_MODEL", "RomModel", "fit_joint_densities"]

#: Name of the model shipped with romkit (fitted on mocap_samples/synth_arm_*.bvh).
DEFAULT_MODEL = "default_rom.npz"


def _fit_density(st: SwingTwistStats, density_params: dict[str, Any]) -> SwingTwistDensity:
    # the scikit-learn estimator: slow to import; `RomModel.fit` needs only `_fit_table`
    from romkit.rom.density import SwingTwistDensity

    # (the bone axis the statistics were taken about)
    return SwingTwistDensity(axis=st.frame[2], **density_params).fit_stats(st)


def _fit_table(st: SwingTwistStats, density_params: dict[str, Any]) -> FittedTable:
    from romkit.rom.density_fit import fit_table  # fitting only: loading needs none of it

    return fit_table(st, density_params)


def _submit_densities(
    stats, executor, density_params, fit: Callable[..., Any] = _fit_density
) -> dict[str, Callable[..., Any]]:
    """Per joint, a callable returning its fitted density (a task on `executor`, if any)."""
    if executor is None:
        return {j: (lambda st=st: fit(st, density_params)) for j, st in stats.items()}
    futures = {j: executor.submit(fit, st, density_params) for j, st in stats.items()}
    return {j: f.result for j, f in futures.items()}


def _collect(pending: dict[str, Callable[[], Any]], progress) -> dict[str, Any]:
    out = {}
    for joint, get in pending.items():
        out[joint] = get()
        if progress is not None:
            progress(len(out), len(pending))
    return out


def fit_joint_densities(
    stats: dict[str, SwingTwistStats],
    *,
    executor: Executor | None = None,
    progress: Callable[[int, int], None] | None = None,
    **density_params: Any,
) -> dict[str, SwingTwistDensity]:
    """Fit one `SwingTwistDensity` per joint from merged statistics (the reduce step).

    With `executor`, one task per joint; ``progress(done, total)`` after each joint.
    """
    return _collect(_submit_densities(stats, executor, density_params), progress)


class RomModel:
    """A learnt arm range of motion.

    Parameters
    ----------
    densities : dict of str to SwingTwistDensity
        Fitted densities keyed by joint: the arm roles `ARM_JOINTS` (used by
        `densities`) and any skeleton joints fitted by name.
    limits : LearntLimits, optional
        Learnt limits of the 7 arm angles.
    provenance : dict, optional
        JSON-able facts: takes, frames, skeleton joints per take, notes.
    swivel : SwivelDensity, optional
        The pose-conditioned density of the swivel angle (`romkit.rom.conditional`),
        the ``density: joint`` term of the naturalness cost; files of version 1 have none.
    feasible : JointLimits, optional
        The learnt feasibility box of the swivel search (``limits: learnt``,
        `romkit.rom.conditional.data_limits` of the fitted angles); version 2 files only.

    Attributes
    ----------
    tables_ : dict of str to SwingTwistTable
        Per joint, the density's table: what `log_pdf`, `pdf` and `densities` evaluate
        (numpy only).
    densities_ : dict of str to SwingTwistDensity
        The scikit-learn estimators; a loaded model builds them from its file's state on
        first access (so evaluating a loaded model never imports scikit-learn).
    """

    def __init__(
        self,
        densities: dict[str, SwingTwistDensity],
        limits: LearntLimits | None = None,
        provenance: dict[str, Any] | None = None,
        swivel: SwivelDensity | None = None,
        feasible: JointLimits | None = None,
    ) -> None:
        self._densities: dict[str, SwingTwistDensity] | None = dict(densities)
        self._states: dict[str, dict[str, Any]] = {}
        self._fitted: dict[str, FittedTable] = {}  # set by `fit`: statistics, caps
        self.tables_ = {j: d.table_evaluator() for j, d in self._densities.items()}
        self.limits = limits
        self.provenance = dict(provenance or {})
        self.swivel = swivel
        self.feasible = feasible
        self.header_: dict[str, Any] = {}  # the file's header, set by `load`

    @classmethod
    def _from_states(
        cls,
        states: dict[str, dict[str, Any]],
        limits: LearntLimits | None,
        provenance: dict[str, Any] | None,
        swivel: SwivelDensity | None = None,
        feasible: JointLimits | None = None,
    ) -> RomModel:
        """A model of stored density states: tables now, estimators on demand."""
        model = cls({}, limits, provenance, swivel, feasible)
        model.tables_ = {j: SwingTwistTable.from_state(s) for j, s in states.items()}
        model._states = states
        model._densities = None
        return model

    @property
    def densities_(self) -> dict[str, SwingTwistDensity]:
        """Per joint, the fitted `SwingTwistDensity` (built from the file's state if loaded)."""
        if self._densities is None:
            from romkit.rom.density import SwingTwistDensity

            out = {j: SwingTwistDensity.from_state(s) for j, s in self._states.items()}
            for j, f in self._fitted.items():  # a fitted model's estimators have its statistics
                out[j].stats_, out[j].samples_ = f.stats_, f.stats_.extra.get("samples")
                out[j].bandwidth_capped_ = f.bandwidth_capped_
            self._densities = out
        return self._densities

    def density_params(self, joint: str) -> dict[str, Any]:
        """A joint's density parameters and fitted values, without building its estimator.

        Parameters
        ----------
        joint : str
            One of `all_joints`.

        Returns
        -------
        dict
            The ``"params"`` of `SwingTwistDensity.get_state`: ``bandwidth_``,
            ``twist_bandwidth_``, ``n_frames_``, ``n_singular_``, ``grid``, ``axis``, ...
        """
        if self._densities is None:
            return dict(self._states[joint]["params"])
        return state_of_density(self._densities[joint])["params"]

    # ------------------------------------------------------------------ fitting
    @classmethod
    def fit(
        cls,
        stats: dict[str, SwingTwistStats],
        angles: np.ndarray | None = None,
        *,
        provenance: dict[str, Any] | None = None,
        limit_samples: int | None = None,
        limit_params: dict[str, Any] | None = None,
        random_state: int | None = 0,
        executor: Executor | None = None,
        progress: Callable[[str, int, int], None] | None = None,
        **density_params: Any,
    ) -> RomModel:
        """A model from merged per-joint statistics and the pooled arm angles.

        Parameters
        ----------
        stats : dict of str to SwingTwistStats
            Per joint, e.g. from `SwingTwistDensity.accumulate` on each take, merged.
        angles : ndarray, shape (n, 7), optional
            Arm angles for the learnt limits; no limits when None.
        limit_samples : int or None
            The limit fit uses a seeded random subset of this many samples
            per angle (None, the default: all).
        limit_params : dict, optional
            More settings of `romkit.rom.limits.EndpointEstimator` (e.g. ``n_steps``).
        executor : concurrent.futures.Executor, optional
            Fits the joints' densities and the angles' limits as parallel tasks.
        progress : callable, optional
            ``progress(stage, done, total)``, stage ``"densities"`` or ``"limits"``.
        **density_params
            Passed to `SwingTwistDensity` (bandwidths, grid, ...).
        """

        def stage(name: str) -> Callable[[int, int], None] | None:
            return None if progress is None else (lambda d, t: progress(name, d, t))

        want_limits = angles is not None and len(angles) and any(j in stats for j in ARM_JOINTS)
        # numpy only (`density_fit`): the estimators are built from the tables on demand
        pending = _submit_densities(stats, executor, density_params, _fit_table)
        if executor is None:
            fitted = _collect(pending, stage("densities"))
        limits = None  # with an executor the densities' tasks run beside the limits
        if want_limits:
            assert angles is not None  # `want_limits` implies it
            from romkit.rom.limits import estimate_limits  # fitting only

            limits = estimate_limits(
                angles, max_samples=limit_samples, random_state=random_state,
                executor=executor, progress=stage("limits"), **(limit_params or {}),
            )  # fmt: skip
        if executor is not None:
            fitted = _collect(pending, stage("densities"))
        model = cls._from_states({j: state_of_density(f) for j, f in fitted.items()}, limits,
                                 provenance)  # fmt: skip
        model._fitted = fitted
        return model

    # ------------------------------------------------------------------ evaluation
    @property
    def joints(self) -> tuple[str, ...]:
        """The arm joints this model has densities for (those `densities` uses)."""
        return tuple(j for j in ARM_JOINTS if j in self.tables_)

    @property
    def all_joints(self) -> tuple[str, ...]:
        """Every joint with a density: the arm joints, then skeleton joints by name."""
        return self.joints + tuple(j for j in self.tables_ if j not in ARM_JOINTS)

    def log_pdf(self, joint: str, rotations: np.ndarray, *, exact: bool = False) -> np.ndarray:
        """Log density of rotations of one joint.

        Parameters
        ----------
        joint : str
            One of `joints`.
        rotations : array-like, shape (..., 4)
            Scalar-last quaternions in the joint's anatomical frame.
        exact : bool
            Evaluate the KDE exactly instead of from the table (needs the samples,
            so only on a freshly fitted model).
        """
        if joint not in self.tables_:
            raise KeyError(f"No density for joint {joint!r}; the model has {self.all_joints}")
        q = np.asarray(rotations, dtype=float)
        if q.shape[-1:] != (4,):
            raise ValueError(f"Expected `rotations` to have shape (..., 4), got {q.shape}")
        if exact:
            flat = self.densities_[joint].score_samples(q.reshape(-1, 4), exact=True)
        else:
            flat = self.tables_[joint].score_samples(q.reshape(-1, 4))
        return flat.reshape(q.shape[:-1])

    def pdf(self, joint: str, rotations: np.ndarray, *, exact: bool = False) -> np.ndarray:
        """Density (per steradian per radian) of rotations of one joint; see `log_pdf`."""
        return np.exp(self.log_pdf(joint, rotations, exact=exact))

    def densities(self, v: np.ndarray) -> np.ndarray:
        """Per-joint densities of arm postures, for eq. 5 of the naturalness cost.

        Parameters
        ----------
        v : array-like, shape (..., 7)
            Anatomical angles, radians.

        Returns
        -------
        ndarray, shape (..., n_joints)
            Densities of the shoulder, elbow and wrist rotations the angles give
            (0 where a rotation is singular for its swing-twist chart).
        """
        v = np.asarray(v, dtype=float)
        if v.shape[-1:] != (7,):
            raise ValueError(f"Expected `v` to have shape (..., 7), got {v.shape}")
        q = arm_joint_quaternions_from_angles(v)
        out = np.stack([self.pdf(j, q[j]) for j in self.joints], axis=-1)
        return np.nan_to_num(out, nan=0.0)

    # ------------------------------------------------------------------ files
    def save(
        self, path: str | os.PathLike, *, overwrite: bool = True, compress: bool = True
    ) -> None:
        """Write the model as a versioned ``.npz`` with a JSON header, atomically.

        Parameters
        ----------
        path : str or path-like
            A regular file or a new path (links, devices and FIFOs are refused).
        overwrite : bool, default True
            Whether an existing file may be replaced (else `FileExistsError`).
        compress : bool, default True
            Deflate the arrays (``np.savez_compressed``); False stores them as they are,
            ~3x the bytes, read ~40 ms faster (the shipped default model).
        """
        header: dict[str, Any] = {
            "romkit_version": __version__,
            "conventions": CONVENTIONS,
            "provenance": self.provenance,
            "joints": {},
        }
        arrays: dict[str, np.ndarray] = {}
        for joint in self.all_joints:
            # a fitted or loaded model saves its states, building no estimator
            state = dict(
                self._states[joint] if self._densities is None
                else self._densities[joint].get_state()
            )  # fmt: skip
            header["joints"][joint] = state.pop("params")
            for k, a in state.items():
                arrays[f"{joint}/{k}"] = np.asarray(a)
        if self.limits is not None:
            la, meta = self.limits.to_state()
            header["limits"] = meta
            arrays.update({f"limits/{k}": np.asarray(a) for k, a in la.items()})
        if self.swivel is not None:
            header["swivel"], sa = self.swivel.to_arrays()
            arrays.update({f"swivel/{k}": np.asarray(a) for k, a in sa.items()})
        if self.feasible is not None:
            f = self.feasible
            header["feasible"] = {"names": list(f.names), "source": f.source}
            arrays["feasible/lower"] = np.asarray(self.feasible.lower, dtype=float)
            arrays["feasible/upper"] = np.asarray(self.feasible.upper, dtype=float)
        write_model_file(path, header, arrays, overwrite=overwrite, compress=compress)

    @classmethod
    def load(cls, path: str | os.PathLike) -> RomModel:
        """Read a model written by `save`.

        Raises
        ------
        RomModelFileError
            If the file is corrupted, not a romkit ROM model, of an unknown version, or
            beyond the size limits (see `romkit.rom.modelfile.read_model_file`).
        FileNotFoundError
            If the file does not exist.
        """
        header, arrays = read_model_file(path)
        try:
            states = {}
            for joint, params in header["joints"].items():
                prefix = f"{joint}/"
                state = {k[len(prefix) :]: a for k, a in arrays.items() if k.startswith(prefix)}
                state["params"] = params
                states[joint] = state
            limits = None
            if "limits" in header:
                la = {k[len("limits/") :]: a for k, a in arrays.items() if k.startswith("limits/")}
                limits = LearntLimits.from_state(la, header["limits"])
            swivel = None
            if "swivel" in header:
                sa = {k[len("swivel/") :]: a for k, a in arrays.items() if k.startswith("swivel/")}
                swivel = SwivelDensity.from_arrays(header["swivel"], sa)
            feasible = None
            if "feasible" in header:
                f = header["feasible"]
                feasible = JointLimits(
                    arrays["feasible/lower"], arrays["feasible/upper"], tuple(f["names"]),
                    f.get("source", ""),
                )  # fmt: skip
            model = cls._from_states(states, limits, header.get("provenance"), swivel, feasible)
        except (KeyError, TypeError, ValueError, IndexError, ArithmeticError) as exc:
            # read_model_file checked the header and arrays; this is a safety net
            raise RomModelFileError(f"{os.fspath(path)}: corrupted ROM model ({exc})") from None
        model.header_ = header
        return model

    @classmethod
    def default(cls) -> RomModel:
        """The model shipped with romkit, fitted on its synthetic sample takes."""
        ref = resources.files("romkit") / "data" / DEFAULT_MODEL
        with resources.as_file(ref) as p:
            return cls.load(Path(p))

    def __repr__(self) -> str:
        n = self.provenance.get("n_samples")
        lim = "with" if self.limits is not None else "without"
        sw = "" if self.swivel is None else ", with a swivel density"
        return f"RomModel(joints={list(self.joints)}, samples={n}, {lim} learnt limits{sw})"
