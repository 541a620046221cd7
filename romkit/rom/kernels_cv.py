"""Cross-validation of the kernel densities: folds, held-out log-likelihoods, subsets."""

from __future__ import annotations

import numpy as np

__all__ = ["fold_labels", "heldout_loglik", "heldout_mask", "heldout_scores"]


def fold_labels(n: int, cv) -> np.ndarray:
    """Fold of each sample, shape (n,): ``"loo"`` (own fold) or ``k`` contiguous blocks.

    Contiguous blocks keep neighbouring frames of a take (near-duplicates at mocap rates)
    on the same side of the split, so held-out likelihood is not fooled by them. With
    fewer samples than folds (``n < k``) each sample is its own fold (leave-one-out).
    """
    if isinstance(cv, str):
        if cv != "loo":
            raise ValueError(f"Expected `cv` to be 'loo' or an int >= 2, got {cv!r}")
        return np.arange(n)
    k = int(cv)
    if k < 2:
        raise ValueError(f"Expected `cv` to be 'loo' or an int >= 2, got {cv!r}")
    k = min(k, n)
    return (np.arange(n) * k) // n


def heldout_mask(labels: np.ndarray) -> np.ndarray:
    """``mask[j, i]``: training sample ``i`` may score sample ``j`` (other fold), (m, m)."""
    return labels[:, None] != labels[None, :]


def heldout_loglik(log_k: np.ndarray, w: np.ndarray, mask: np.ndarray) -> float:
    """Weighted mean held-out log density from a matrix of log kernel values.

    Parameters
    ----------
    log_k : ndarray, shape (m, m)
        ``log_k[j, i]``: log kernel of training sample ``i`` at sample ``j``. Overwritten.
    w : ndarray, shape (m,)
        Sample weights.
    mask : ndarray of bool, shape (m, m)
        `heldout_mask`: sample ``j`` is scored by the samples of the other folds.
    """
    np.copyto(log_k, -np.inf, where=~mask)
    mx = np.max(log_k, axis=1, keepdims=True)
    log_k -= mx
    np.exp(log_k, out=log_k)
    den = mask @ w
    with np.errstate(divide="ignore"):
        ll = mx[:, 0] + np.log(log_k @ w) - np.log(den)
    return float(np.sum(w * ll) / np.sum(w))


#: Kernel sums below this (float32) are recomputed in float64 with a per-row shift.
_TINY32 = 1e-30


def heldout_scores(
    g: np.ndarray,
    w: np.ndarray,
    labels: np.ndarray,
    grid: np.ndarray,
    log_norm,
    base: np.ndarray | None = None,
    base_log_norm: float = 0.0,
    rows: np.ndarray | None = None,
) -> np.ndarray:
    """`heldout_loglik` of the kernels ``exp(c g + log_norm(c) [+ base + base_log_norm])``.

    The same scores as ``heldout_loglik(c * g + log_norm(c) + ..., w, heldout_mask(labels))``
    for each ``c`` in `grid`, computed without the mask: each fold's own block (folds are
    runs of equal labels, as `fold_labels` makes them) is set to ``-inf`` once, `g` and
    `base` are shifted once by their row maxima over the other folds, the kernel matrix
    is exponentiated in float32 and summed with one matrix-vector product per ``c``; the
    held-out weights come from the fold totals. Rows whose float32 sum still underflows
    (possible only with `base`) are recomputed in float64 with their exact shift. Scores
    agree with `heldout_loglik` to ~1e-6 (float32 rounding).

    With `rows`, only those samples are held out and scored (each against every sample
    of the other folds): the weighted mean over them estimates the mean over all.

    Parameters
    ----------
    g : ndarray, shape (r, m)
        ``g[j, i] <= 0``: the kernel's exponent per unit concentration (e.g.
        ``x_j . x_i - 1``) at held-out sample ``j`` (``rows[j]``, or ``j`` without `rows`).
    w : ndarray, shape (m,)
        Sample weights.
    labels : ndarray of int, shape (m,)
        Fold of each sample, non-decreasing (`fold_labels`).
    grid : array-like, shape (k,)
        Concentrations.
    log_norm : callable
        ``log_norm(c)``: the log normaliser of the kernel of concentration ``c``.
    base : ndarray, shape (r, m), optional
        A fixed exponent ``<= 0`` added to every kernel (another factor of a product
        kernel), with its log normaliser `base_log_norm`.
    base_log_norm : float
        The log normaliser of the `base` factor, added to every score's kernel.
    rows : ndarray of int, shape (r,), optional
        Increasing indices of the held-out samples scored; default all (``r = m``).

    Returns
    -------
    ndarray, shape (k,)
    """
    labels = np.asarray(labels)
    w = np.asarray(w, dtype=float)
    rows = np.arange(labels.size) if rows is None else np.asarray(rows)
    starts = np.flatnonzero(np.r_[True, labels[1:] != labels[:-1]])
    ends = np.r_[starts[1:], labels.size]
    fold_w = np.add.reduceat(w, starts)
    col_fold = np.repeat(np.arange(starts.size), ends - starts)
    fold_of = col_fold[rows]
    den = np.sum(w) - fold_w[fold_of]
    w_rows = w[rows]
    row_starts = np.asarray(np.searchsorted(rows, starts))
    row_ends = np.asarray(np.searchsorted(rows, ends))

    def own_blocks(a: np.ndarray, value: float) -> None:
        if starts.size == labels.size:
            a[np.arange(rows.size), rows] = value
        else:
            for r0, r1, i0, i1 in zip(row_starts, row_ends, starts, ends, strict=True):
                a[r0:r1, i0:i1] = value

    def shifted(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``a`` minus its row maxima over the other folds (float32), and those maxima."""
        a32 = np.array(a, dtype=np.float32)
        own_blocks(a32, -np.inf)
        top = np.max(a32, axis=1)
        top = np.where(np.isfinite(top), top, 0.0).astype(np.float32)
        a32 -= top[:, None]
        return a32, top.astype(float)

    gs, g_top = shifted(g)
    bs, b_top = (None, 0.0) if base is None else shifted(base)
    w32 = w.astype(np.float32)
    out = np.empty(len(grid))
    e = np.empty_like(gs)
    for n, c in enumerate(grid):
        # exponents c (g - max g) + (base - max base) <= 0; own folds are -inf (exp 0)
        np.multiply(gs, np.float32(c), out=e)
        if bs is not None:
            e += bs
        np.exp(e, out=e)
        # einsum, not BLAS: a BLAS product starts threads that spin on afterwards
        tot = np.einsum("ij,j->i", e, w32).astype(float)
        with np.errstate(divide="ignore"):
            ll = np.log(tot) + c * g_top + b_top
        low = np.flatnonzero(tot < _TINY32)
        if low.size:  # exact, shifted by the true row maximum, where float32 underflows
            lk = c * np.asarray(g[low], dtype=float)
            if base is not None:
                lk += base[low]
            lk[fold_of[low][:, None] == col_fold[None, :]] = -np.inf
            mx = np.max(lk, axis=1, keepdims=True)
            with np.errstate(divide="ignore", invalid="ignore"):
                ll[low] = mx[:, 0] + np.log(np.exp(lk - mx) @ w)
        ll += log_norm(c) + base_log_norm - np.log(den)
        out[n] = float(np.sum(w_rows * ll) / np.sum(w_rows))
    return out


def subsample_index(n: int, m: int) -> np.ndarray:
    """Evenly strided indices (time order kept) of at most `m` of `n` samples."""
    if n <= m:
        return np.arange(n)
    return np.unique(np.linspace(0, n - 1, m).round().astype(np.intp))
