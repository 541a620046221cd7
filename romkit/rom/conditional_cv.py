"""Held-out log-likelihood of the swivel density's bandwidths (`SwivelDensity`'s ``"cv"``).

For one fold, with ``a_ji = -|x_j - x_i|^2 / 2``, ``b_ji = tr(R_i^T R_j) - 3`` and
``c_ji = cos(phi_j - phi_i) - 1`` between held-out frame ``j`` and training frame ``i``,
the held-out log-likelihood of candidate ``(h, k, kappa)`` at ``j`` is::

    log sum_i E_ji exp(kappa c_ji) - log sum_i E_ji + kappa - log(2 pi I0(kappa)),
    E_ji = exp(a_ji / h^2 + k b_ji - max_i (a_ji / h^2 + k b_ji))

The swivel factors ``exp(kappa c)`` are computed once per fold and the pose factors
``E`` once per ``(h, k)``; all ``kappa`` (and the norm) then cost one batched matrix
product instead of a log-sum-exp each. ``E`` and the factors are float32: ``E <= 1``
with a 1 in every row and ``exp(kappa c) >= exp(-2 kappa)``, so every sum is at least
``exp(-2 kappa)`` and the terms lost to float32 underflow (< 1e-38) do not count; the
exponents' float32 rounding moves a score by at most ~1e-5 nats per frame. Rows whose
sum still falls below ``1e-30`` (``kappa`` above ~34) are recomputed in float64 with
the shifted log-sum-exp.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["heldout_grid_scores", "log_i0", "pair_terms"]

#: Kernel sums below this (float32) are recomputed in float64 with a per-row shift.
_TINY32 = 1e-30


def log_i0(kappa: np.ndarray | float) -> np.ndarray:
    """``log I0(kappa)`` with numpy, stable for large `kappa`.

    Parameters
    ----------
    kappa : array-like or float
        Non-negative concentrations.

    Returns
    -------
    ndarray
        ``log I0(kappa)``, same shape.
    """
    k = np.asarray(kappa, dtype=float)
    small = k < 500.0
    ks = np.where(small, k, 0.0)
    kl = np.where(small, 1.0, k)
    big = kl - 0.5 * np.log(2 * np.pi * kl) + np.log1p(1 / (8 * kl) + 9 / (128 * kl * kl))
    return np.where(small, np.log(np.i0(ks)), big)


def pair_terms(Xq: np.ndarray, Xt: np.ndarray, blas: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Squared position distances and ``tr(R_i^T R) - 3`` between query and train.

    Parameters
    ----------
    Xq : ndarray, shape (m, 12)
        Query `pose_features`.
    Xt : ndarray, shape (n, 12)
        Training `pose_features`.
    blas : bool
        Matrix products through BLAS (fastest for large sets); False sums with
        `numpy.einsum`, which starts no BLAS threads (those spin on after a small
        product, costing CPU time on a busy machine).

    Returns
    -------
    d2 : ndarray, shape (m, n)
        Squared distances of the positions, >= 0.
    tr : ndarray, shape (m, n)
        ``tr(R_i^T R_j) - 3``, in ``[-4, 0]``.
    """
    pq, pt = Xq[:, :3], Xt[:, :3]
    if blas:
        dot, rot = pq @ pt.T, Xq[:, 3:] @ Xt[:, 3:].T
    else:
        dot, rot = np.einsum("ik,jk->ij", pq, pt), np.einsum("ik,jk->ij", Xq[:, 3:], Xt[:, 3:])
    d2 = np.sum(pq * pq, 1)[:, None] + np.sum(pt * pt, 1)[None, :] - 2 * dot
    tr = rot - 3.0
    return np.maximum(d2, 0.0), tr


def _lse(a: np.ndarray) -> np.ndarray:
    m = np.max(a, axis=-1, keepdims=True)
    m = np.where(np.isfinite(m), m, 0.0)
    return m[..., 0] + np.log(np.sum(np.exp(a - m), axis=-1))


def heldout_grid_scores(
    X: np.ndarray,
    y: np.ndarray,
    folds: Sequence[np.ndarray],
    grids: Sequence[Sequence[float]],
) -> tuple[np.ndarray, int]:
    """Summed held-out log-likelihoods of every ``(h, k, kappa)`` of the grids.

    Parameters
    ----------
    X : ndarray, shape (n, 12)
        `pose_features` of the selection's frames.
    y : ndarray, shape (n,)
        Their swivel angles, radians.
    folds : sequence of ndarray of bool, shape (n,)
        Held-out masks; a fold holding all or none of the frames is skipped.
    grids : sequence of 3 sequences of float
        Candidate ``h``, ``k`` and ``kappa``.

    Returns
    -------
    total : ndarray, shape (n_h, n_k, n_kappa)
        Sum over held-out frames of their log-likelihood (nats).
    count : int
        Held-out frames scored.
    """
    hs, ks, kaps = (np.asarray(g, dtype=float) for g in grids)
    const = kaps - np.log(2 * np.pi) - log_i0(kaps)
    total = np.zeros((hs.size, ks.size, kaps.size))
    count = 0
    for test in folds:
        if test.all() or not test.any():
            continue
        d2, tr = pair_terms(X[test], X[~test], blas=False)
        cos = np.cos(y[test][:, None] - y[~test][None, :]) - 1.0
        a32, tr32 = (-0.5 * d2).astype(np.float32), tr.astype(np.float32)
        # (n_test, n_train, n_kappa + 1): the swivel factors, once per fold, and a
        # column of ones, so that one batched product gives every numerator and the norm
        v = np.ones(cos.shape + (kaps.size + 1,), dtype=np.float32)
        np.exp(cos[:, :, None] * kaps, out=v[:, :, :-1], casting="same_kind")
        e = np.empty_like(a32)
        tmp = np.empty_like(a32)
        for ia, h in enumerate(hs):
            for ib, k in enumerate(ks):
                np.multiply(a32, np.float32(1.0 / (h * h)), out=e)
                np.multiply(tr32, np.float32(k), out=tmp)
                e += tmp
                e -= np.max(e, axis=1, keepdims=True)
                np.exp(e, out=e)
                sums = np.matmul(e[:, None, :], v)[:, 0, :].astype(float)
                with np.errstate(divide="ignore"):
                    ll = np.log(sums[:, :-1]) - np.log(sums[:, -1:])
                for c in range(kaps.size):  # float32 underflow (large kappa): exact rows
                    low = np.flatnonzero(sums[:, c] < _TINY32)
                    if low.size:
                        lw = -0.5 * d2[low] / (h * h) + k * tr[low]
                        ll[low, c] = _lse(lw + kaps[c] * cos[low]) - _lse(lw)
                total[ia, ib] += np.sum(ll, axis=0) + const * ll.shape[0]
        count += int(test.sum())
    return total, count
