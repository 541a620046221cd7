"""Binned swing-twist statistics, kernel smoothing into a table, table interpolation.

Grid
----
Coordinates are taken in the *bone frame* ``F`` (rows ``e1, e2, axis``; see `bone_frame`):
``theta = arccos(d . axis)`` is the swing angle (0 at rest, pi where the twist is
singular), ``phi = atan2(d . e2, d . e1)`` the swing azimuth, ``tau`` the twist. The grid
is regular in ``(theta, phi, tau)``: ``n_theta`` x ``n_phi`` x ``n_tau`` cells (default
180 x 360 x 120: 1 deg x 1 deg x 3 deg); node ``(i, j, k)`` is the cell centre. It is not
equal-area: its cells are never larger than the equatorial ones (so the binning error is
bounded by theirs everywhere) and are smaller towards the poles, which costs pi/2 more
cells than an equal-area grid of the same worst-case size, and buys an exact FFT smoothing
along ``phi`` and ``tau`` and a trilinear lookup.

Pipeline
--------
1. `SwingTwistStats.from_samples` bins weighted samples (O(N), one ``bincount``) and keeps a
   weighted reservoir of at most ``max_keep`` samples for bandwidth selection.
   Statistics add: ``a + b`` (or `SwingTwistStats.merge`) is the statistics of both takes.
2. `smooth_table` convolves the bins with the vMF kernel (concentration ``kappa``) on the
   sphere and the von Mises kernel (``nu``) on the twist: the value at node ``g`` is
   ``sum_b c_b K_kappa(d_g . d_b) V_nu(tau_g - tau_b) / sum_b c_b``, the KDE of the binned
   samples. It returns the log density table, padded for wrap-around.
3. `interpolate_log` evaluates the table trilinearly in the log density.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from romkit.rom.norms import log_vm_norm, log_vmf_norm

__all__ = ["SwingTwistGrid", "SwingTwistStats", "bone_frame", "interpolate_log", "smooth_table"]

TWO_PI = 2.0 * np.pi
#: Table values below this fraction of the maximum are floored (FFT round-off lives there).
TABLE_FLOOR = 1e-12
#: Multiply-adds of the smoothing's swing product below which it runs without BLAS.
_EINSUM_MAX = 2e8


def bone_frame(axis) -> np.ndarray:
    """Orthonormal frame ``(e1, e2, axis)`` as rows, shape (3, 3).

    ``e1`` is the world x axis made perpendicular to `axis` (the world z axis if `axis` is
    within 10 deg of x), ``e2 = axis x e1``.
    """
    a = np.asarray(axis, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)) or not np.any(a):
        raise ValueError(f"Expected `axis` to be a finite non-zero vector of shape (3,), got {a}")
    a = a / np.linalg.norm(a)
    ref = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < np.cos(np.radians(10)) else np.eye(3)[2]
    e1 = ref - (ref @ a) * a
    e1 /= np.linalg.norm(e1)
    return np.stack([e1, np.cross(a, e1), a])


@dataclass(frozen=True)
class SwingTwistGrid:
    """A regular ``(theta, phi, tau)`` grid (see the module notes)."""

    n_theta: int = 180
    n_phi: int = 360
    n_tau: int = 120

    def __post_init__(self):
        if self.n_theta < 2 or self.n_phi < 4 or self.n_tau < 4 or self.n_phi % 2:
            raise ValueError(f"Expected n_theta >= 2, even n_phi >= 4, n_tau >= 4, got {self}")

    @property
    def shape(self) -> tuple[int, int, int]:
        return (self.n_theta, self.n_phi, self.n_tau)

    @property
    def spacing(self) -> tuple[float, float, float]:
        """Cell sizes ``(dtheta, dphi, dtau)`` in radians."""
        return (np.pi / self.n_theta, TWO_PI / self.n_phi, TWO_PI / self.n_tau)

    def centres(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Node coordinates ``theta (n_theta,), phi (n_phi,), tau (n_tau,)``."""
        dt, dp, du = self.spacing
        return (
            (np.arange(self.n_theta) + 0.5) * dt,
            -np.pi + (np.arange(self.n_phi) + 0.5) * dp,
            -np.pi + (np.arange(self.n_tau) + 0.5) * du,
        )

    def flat_index(self, theta, phi, tau) -> np.ndarray:
        """Cell of each sample (nearest node), flat C-order index, shape (n,)."""
        dt, dp, du = self.spacing
        i = np.minimum((theta / dt).astype(np.intp), self.n_theta - 1)
        j = ((phi + np.pi) / dp).astype(np.intp) % self.n_phi
        k = ((tau + np.pi) / du).astype(np.intp) % self.n_tau
        return (i * self.n_phi + j) * self.n_tau + k


def _reservoir(keys, order, arrays, m):
    """Keep the `m` largest keys (weighted sampling without replacement), in time order."""
    if keys.shape[0] > m:
        top = np.argpartition(keys, -m)[-m:]
        keys, order, arrays = keys[top], order[top], [a[top] for a in arrays]
    s = np.argsort(order, kind="stable")
    return keys[s], order[s], [a[s] for a in arrays]


@dataclass
class SwingTwistStats:
    """Additive sufficient statistics of weighted swing-twist samples of one joint.

    Attributes
    ----------
    grid : SwingTwistGrid
    frame : ndarray, shape (3, 3)
        The bone frame the coordinates are in.
    counts : ndarray, shape grid.shape
        Sum of weights per cell.
    n_frames : int
        Samples binned (singular ones excluded).
    keep_dir, keep_tau, keep_w, keep_key, keep_order : ndarray
        Reservoir (at most ``max_keep``) of directions in the bone frame (m, 3), twists,
        weights, reservoir keys ``log(u) / w`` and positions in time (m,).
    max_keep : int
    extra : dict
        ``"n_singular"`` (singular samples dropped) and, optionally, ``"samples"``: the
        binned samples ``(d_bone, tau, w)`` for exact evaluation. Merged too, not saved.
    """

    grid: SwingTwistGrid
    frame: np.ndarray
    counts: np.ndarray
    n_frames: int
    keep_dir: np.ndarray
    keep_tau: np.ndarray
    keep_w: np.ndarray
    keep_key: np.ndarray
    keep_order: np.ndarray
    max_keep: int = 2000
    extra: dict = field(default_factory=dict)

    @classmethod
    def from_samples(cls, d_bone, tau, w, grid, frame, max_keep=2000, random_state=None):
        """Statistics of samples already in the bone frame.

        Parameters
        ----------
        d_bone : ndarray, shape (n, 3)
            Unit swing directions in the bone frame (``z`` = bone axis).
        tau : ndarray, shape (n,)
            Finite twists.
        w : ndarray, shape (n,)
            Non-negative weights.
        """
        theta = np.arccos(np.clip(d_bone[:, 2], -1.0, 1.0))
        phi = np.arctan2(d_bone[:, 1], d_bone[:, 0])
        idx = grid.flat_index(theta, phi, tau)
        counts = np.bincount(idx, weights=w, minlength=int(np.prod(grid.shape)))
        if isinstance(random_state, (int, np.integer)):  # own stream, not the caller's data
            random_state = np.random.SeedSequence([int(random_state), 0x5EED])
        rng = np.random.default_rng(random_state)
        with np.errstate(divide="ignore"):
            keys = np.log(rng.random(w.shape[0])) / w
        keys, order, (kd, kt, kw) = _reservoir(
            keys, np.arange(w.shape[0], dtype=float), [d_bone, tau, w], max_keep
        )
        return cls(grid, np.asarray(frame, float), counts.reshape(grid.shape), int(w.shape[0]),
                   kd, kt, kw, keys, order, max_keep)  # fmt: skip

    @property
    def total_weight(self) -> float:
        return float(np.sum(self.counts))

    def merge(self, other: SwingTwistStats) -> SwingTwistStats:
        """Statistics of both (``other``'s frames come after ``self``'s in time)."""
        if self.grid != other.grid or not np.allclose(self.frame, other.frame):
            raise ValueError("Cannot merge statistics of different grids or bone frames")
        m = max(self.max_keep, other.max_keep)
        keys, order, arrays = _reservoir(
            np.concatenate([self.keep_key, other.keep_key]),
            np.concatenate([self.keep_order, other.keep_order + self.n_frames]),
            [np.concatenate([a, b]) for a, b in (
                (self.keep_dir, other.keep_dir), (self.keep_tau, other.keep_tau),
                (self.keep_w, other.keep_w))],
            m,
        )  # fmt: skip
        d, tau, w = arrays
        n = self.n_frames + other.n_frames
        out = SwingTwistStats(self.grid, self.frame, self.counts + other.counts, n,
                              d, tau, w, keys, order, m)  # fmt: skip
        out.extra["n_singular"] = self.extra.get("n_singular", 0) + other.extra.get("n_singular", 0)
        sa, sb = self.extra.get("samples"), other.extra.get("samples")
        if sa is not None and sb is not None:
            out.extra["samples"] = tuple(np.concatenate(p) for p in zip(sa, sb, strict=True))
        return out

    __add__ = merge

    def get_state(self) -> dict:
        """Plain arrays and JSON-able values (for an ``.npz``)."""
        g = self.grid
        return {"grid_shape": np.array([g.n_theta, g.n_phi, g.n_tau]), "frame": self.frame,
                "counts": self.counts, "n_frames": self.n_frames, "keep_dir": self.keep_dir,
                "keep_tau": self.keep_tau, "keep_w": self.keep_w, "keep_key": self.keep_key,
                "keep_order": self.keep_order, "max_keep": self.max_keep}  # fmt: skip

    @classmethod
    def from_state(cls, state: dict) -> SwingTwistStats:
        """Rebuild from `get_state` output."""
        g = SwingTwistGrid(*(int(v) for v in np.asarray(state["grid_shape"])))
        a = {
            k: np.asarray(state[k], float)
            for k in ("frame", "counts", "keep_dir", "keep_tau", "keep_w", "keep_key", "keep_order")
        }
        return cls(g, a["frame"], a["counts"].reshape(g.shape), int(state["n_frames"]),
                   a["keep_dir"].reshape(-1, 3), a["keep_tau"], a["keep_w"], a["keep_key"],
                   a["keep_order"], int(state["max_keep"]))  # fmt: skip


def smooth_table(counts: np.ndarray, grid: SwingTwistGrid, kappa: float, nu: float) -> np.ndarray:
    """Log density table of the binned KDE at the grid nodes, padded for interpolation.

    Parameters
    ----------
    counts : ndarray, shape grid.shape
        Binned weights (not all zero).
    kappa, nu : float
        vMF (swing) and von Mises (twist) kernel concentrations.

    Returns
    -------
    ndarray, float32, shape (n_theta + 2, n_phi + 1, n_tau + 1)
        Log density w.r.t. area x twist angle. Row 0 and row ``n_theta + 1`` are ghost rows
        across the poles (``theta -> -theta``, ``phi -> phi + pi``); the last column along
        ``phi`` and ``tau`` repeats the first (wrap-around).
    """
    nt, nphi, ntau = grid.shape
    theta, _, _ = grid.centres()
    _, dp, du = grid.spacing
    # only rows holding data (source) and rows the kernel reaches from them (target)
    rows = np.flatnonzero(np.any(counts > 0, axis=(1, 2)))
    gap = np.min(np.abs(theta[:, None] - theta[None, rows]), axis=1)
    reach = np.flatnonzero(kappa * (1.0 - np.cos(gap)) < -np.log(TABLE_FLOOR) + 5.0)
    # twist: circular convolution with the von Mises kernel at the bin offsets
    off = np.arange(ntau) * du
    v = np.exp(log_vm_norm(nu) + nu * (np.cos(off) - 1.0)) / np.sum(counts)
    c = np.fft.irfft(np.fft.rfft(counts[rows], axis=2) * np.fft.rfft(v), n=ntau, axis=2)
    # swing: for each (theta_i, theta_k) the kernel is circular in phi_j - phi_l
    ct, st = np.cos(theta), np.sin(theta)
    cos_dphi = np.cos(np.arange(nphi) * dp)
    expo = (ct[reach, None, None] * ct[None, rows, None]
            + st[reach, None, None] * st[None, rows, None] * cos_dphi - 1.0)  # fmt: skip
    k_hat = np.fft.rfft(np.exp(kappa * expo + log_vmf_norm(kappa)), axis=2).real
    # the kernel's phi spectrum decays like exp(-m^2 / 2 kappa): drop the negligible tail
    big = np.flatnonzero(np.max(np.abs(k_hat), axis=(0, 1)) > 1e-15 * np.max(k_hat))
    mm = int(big[-1]) + 1 if big.size else 1
    k_hat = np.ascontiguousarray(k_hat[..., :mm].transpose(2, 0, 1))  # (m, reach, rows)
    c_hat = np.fft.rfft(c, axis=1)[:, :mm]  # (rows, m, ntau)
    c_ri = np.ascontiguousarray(
        np.concatenate([c_hat.real, c_hat.imag], axis=2).transpose(1, 0, 2)
    )  # (m, rows, 2 ntau)
    if k_hat.size * c_ri.shape[2] < _EINSUM_MAX:
        # a small product: einsum, as BLAS's threads spin on afterwards (CPU time x3-5)
        t_ri = np.einsum("mrk,mkt->mrt", k_hat, c_ri).transpose(1, 0, 2)  # (reach, m, 2 ntau)
    else:
        t_ri = np.matmul(k_hat, c_ri).transpose(1, 0, 2)
    part = np.fft.irfft(t_ri[..., :ntau] + 1j * t_ri[..., ntau:], n=nphi, axis=1)
    floor = TABLE_FLOOR * part.max()
    table = np.full(grid.shape, np.log(floor))
    table[reach] = np.log(np.maximum(part, floor))
    out = np.empty((nt + 2, nphi + 1, ntau + 1), dtype=np.float32)
    out[1:-1, :nphi, :ntau] = table
    out[0, :nphi, :ntau] = np.roll(table[0], nphi // 2, axis=0)
    out[-1, :nphi, :ntau] = np.roll(table[-1], nphi // 2, axis=0)
    out[:, nphi, :] = out[:, 0, :]
    out[:, :, ntau] = out[:, :, 0]
    return out


def interpolate_log(table: np.ndarray, grid: SwingTwistGrid, theta, phi, tau) -> np.ndarray:
    """Trilinear interpolation of a `smooth_table` output at ``(theta, phi, tau)`` (n,)."""
    nt, nphi, ntau = grid.shape
    dt, dp, du = grid.spacing
    flat = table.reshape(-1)
    s_t, s_p = (nphi + 1) * (ntau + 1), ntau + 1
    u = theta * (1.0 / dt) + 0.5
    i = np.minimum(u.astype(np.intp), nt)
    fu = u - i
    v = (phi + np.pi) * (1.0 / dp) + (nphi - 0.5)
    j = v.astype(np.intp)
    fv = v - j
    j %= nphi
    x = (tau + np.pi) * (1.0 / du) + (ntau - 0.5)
    k = x.astype(np.intp)
    fx = x - k
    k %= ntau
    b = i * s_t + j * s_p + k
    g = [flat.take(b + o) for o in (0, 1, s_p, s_p + 1, s_t, s_t + 1, s_t + s_p, s_t + s_p + 1)]
    a0 = g[0] + fx * (g[1] - g[0])
    a1 = g[2] + fx * (g[3] - g[2])
    a2 = g[4] + fx * (g[5] - g[4])
    a3 = g[6] + fx * (g[7] - g[6])
    b0 = a0 + fv * (a1 - a0)
    b1 = a2 + fv * (a3 - a2)
    return b0 + fu * (b1 - b0)
