"""Learnt joint limits, the result: `LearntLimits`, the endpoints of several angles.

Light on purpose (numpy only): a loaded `RomModel` carries one, and loading a model must
not import the fitting machinery of `romkit.rom.limits`, which re-exports it.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from romkit.arm.joint_limits import JointLimits

__all__ = ["LearntLimits"]


@dataclass(frozen=True)
class LearntLimits:
    """Learnt endpoints of several angles, with their uncertainty.

    Parameters
    ----------
    names : tuple of str, length n
    lower, upper, sigma : ndarray, shape (n,)
        Posterior medians in radians.
    lower_interval, upper_interval, sigma_interval : ndarray, shape (n, 2)
        Equal-tailed 95% intervals in radians.
    n_samples : ndarray of int, shape (n,)
        Samples used per angle.
    autocorr_time : ndarray, shape (n, 3) or (n, 5)
        Autocorrelation times (steps) of ``(L, U, log sigma)``, and ``(wL, wU)`` for
        dwell fits, or, for angles fitted by importance sampling, the draws per
        effective draw (`EndpointEstimator.autocorr_time_`).
    converged : ndarray of bool, shape (n,)
        The chain is long enough, or the importance draws passed their diagnostic.
    raw_min, raw_max : ndarray, shape (n,)
        Minimum and maximum of the samples (radians), for comparison.
    outlier_share : ndarray, shape (n,)
        `EndpointEstimator.outlier_share_` per angle.
    source : str
        A description of where the limits come from.
    dwell_lower, dwell_upper : ndarray, shape (n,), optional
        Posterior medians of the end-range dwell weights ``wL, wU``
        (`EndpointEstimator.dwell_lower_`); zeros when omitted (a fit without dwell).
    """

    names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    sigma: np.ndarray
    lower_interval: np.ndarray
    upper_interval: np.ndarray
    sigma_interval: np.ndarray
    n_samples: np.ndarray
    autocorr_time: np.ndarray
    converged: np.ndarray
    raw_min: np.ndarray
    raw_max: np.ndarray
    outlier_share: np.ndarray
    source: str = "learnt (romkit.rom.limits)"
    dwell_lower: np.ndarray | None = None
    dwell_upper: np.ndarray | None = None

    _ARRAYS = (
        "lower",
        "upper",
        "sigma",
        "lower_interval",
        "upper_interval",
        "sigma_interval",
        "n_samples",
        "autocorr_time",
        "converged",
        "raw_min",
        "raw_max",
        "outlier_share",
        "dwell_lower",
        "dwell_upper",
    )
    #: Arrays that `from_state` may do without (states written before dwell): zeros.
    _OPTIONAL = ("dwell_lower", "dwell_upper")

    def __post_init__(self) -> None:
        names = tuple(str(n) for n in self.names)
        n = len(names)
        shapes = {
            "lower": (n,),
            "upper": (n,),
            "sigma": (n,),
            "lower_interval": (n, 2),
            "upper_interval": (n, 2),
            "sigma_interval": (n, 2),
            "n_samples": (n,),
            "autocorr_time": (n, 3),
            "converged": (n,),
            "raw_min": (n,),
            "raw_max": (n,),
            "outlier_share": (n,),
            "dwell_lower": (n,),
            "dwell_upper": (n,),
        }
        dtypes = {"n_samples": np.int64, "converged": bool}
        object.__setattr__(self, "names", names)
        for key, shape in shapes.items():
            value = getattr(self, key)
            if value is None and key in self._OPTIONAL:
                value = np.zeros(n)
            arr = np.array(value, dtype=dtypes.get(key, float))
            if key == "autocorr_time" and arr.shape == (n, 5):
                shape = (n, 5)
            if arr.shape != shape:
                raise ValueError(f"Expected `{key}` to have shape {shape}, got {arr.shape}")
            arr.setflags(write=False)
            object.__setattr__(self, key, arr)

    def as_joint_limits(self, bound: str = "median") -> JointLimits:
        """The learnt box as `JointLimits`, to replace the reference limits.

        Parameters
        ----------
        bound : {"median", "outer", "inner"}, default "median"
            Posterior medians, or the 95% interval ends that give the widest
            (``lower_interval[:, 0]``, ``upper_interval[:, 1]``) or the narrowest box.

        Returns
        -------
        JointLimits
        """
        if bound == "median":
            lo, hi = self.lower, self.upper
        elif bound == "outer":
            lo, hi = self.lower_interval[:, 0], self.upper_interval[:, 1]
        elif bound == "inner":
            lo, hi = self.lower_interval[:, 1], self.upper_interval[:, 0]
        else:
            raise ValueError(f'Expected bound "median", "outer" or "inner", got {bound!r}')
        return JointLimits(lo, hi, self.names, f"{self.source} [{bound}]")

    @property
    def lower_degrees(self) -> np.ndarray:
        """Median lower limits in degrees."""
        return np.degrees(self.lower)

    @property
    def upper_degrees(self) -> np.ndarray:
        """Median upper limits in degrees."""
        return np.degrees(self.upper)

    def to_state(self) -> tuple[dict[str, np.ndarray], dict]:
        """Plain arrays and a JSON-able header, for an ``.npz`` without pickle.

        Returns
        -------
        arrays : dict of str to ndarray
            Numeric arrays (float, int64, bool), keyed by field name.
        meta : dict
            ``{"names": [...], "source": str}``.
        """
        arrays = {k: np.array(getattr(self, k)) for k in self._ARRAYS}
        meta = {"names": list(self.names), "source": self.source}
        json.dumps(meta)
        return arrays, meta

    @classmethod
    def from_state(cls, arrays: Mapping[str, np.ndarray], meta: Mapping) -> LearntLimits:
        """Inverse of `to_state`.

        Parameters
        ----------
        arrays : mapping of str to array-like
        meta : mapping
            With ``"names"`` and optionally ``"source"``.

        Returns
        -------
        LearntLimits

        Notes
        -----
        States without ``dwell_lower`` / ``dwell_upper`` (written before the dwell model)
        load with zero dwell weights, which is what their plain noisy-uniform fit assumed.
        """
        missing = [k for k in cls._ARRAYS if k not in arrays and k not in cls._OPTIONAL]
        if missing or "names" not in meta:
            raise ValueError(f"Learnt-limits state is missing {missing or ['names']}")
        kwargs = {k: np.asarray(arrays[k]) for k in cls._ARRAYS if k in arrays}
        return cls(names=tuple(meta["names"]), source=str(meta.get("source", "")), **kwargs)
