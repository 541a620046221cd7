"""The `Skeleton`: joint tree, rest offsets, channel layout and End Sites."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["CHANNEL_NAMES", "Skeleton"]

#: Canonical channel names, in the spelling `write_bvh` uses.
CHANNEL_NAMES = (
    "Xposition",
    "Yposition",
    "Zposition",
    "Xrotation",
    "Yrotation",
    "Zrotation",
)


@dataclass(frozen=True, eq=False)
class Skeleton:
    """A forest of joints in topological order.

    Parameters
    ----------
    names : sequence of str, length n_joints
        Unique joint names.
    parents : array-like of int, shape (n_joints,)
        Index of each joint's parent, ``-1`` for a root. Every parent index is
        smaller than its child's index (topological order).
    offsets : array-like, shape (n_joints, 3)
        Rest translation of each joint from its parent, in metres, in the parent's
        frame. For a root it is the position in the world frame.
    channels : sequence of tuple of str, length n_joints
        The animated channels of each joint in file order, spelled as in
        `CHANNEL_NAMES`. Empty for a joint without channels.
    end_site_parents : array-like of int, shape (n_end_sites,), optional
        The joint each End Site hangs from.
    end_site_offsets : array-like, shape (n_end_sites, 3), optional
        Offset of each End Site from its joint, in metres.

    Notes
    -----
    A skeleton is immutable; `with_offsets` returns a scaled or edited copy.
    """

    names: tuple[str, ...]
    parents: np.ndarray
    offsets: np.ndarray
    channels: tuple[tuple[str, ...], ...]
    end_site_parents: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.intp))
    end_site_offsets: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))

    def __post_init__(self) -> None:
        names = tuple(str(n) for n in self.names)
        n = len(names)
        if n == 0:
            raise ValueError("Expected a skeleton with at least one joint, got none")
        if len(set(names)) != n:
            dup = sorted({x for x in names if names.count(x) > 1})
            raise ValueError(f"Expected unique joint names, got duplicates {dup}")
        parents = np.asarray(self.parents, dtype=np.intp).reshape(-1)
        if parents.shape != (n,):
            raise ValueError(f"Expected `parents` to have shape ({n},), got {parents.shape}")
        bad = np.flatnonzero((parents >= np.arange(n)) | (parents < -1))
        if bad.size:
            raise ValueError(
                "Expected joints in topological order (parent index < joint index), "
                f"got parent {parents[bad[0]]} for joint {bad[0]} ({names[bad[0]]!r})"
            )
        offsets = np.array(self.offsets, dtype=float).reshape(-1, 3) if n else np.zeros((0, 3))
        if offsets.shape != (n, 3):
            raise ValueError(f"Expected `offsets` to have shape ({n}, 3), got {offsets.shape}")
        channels = tuple(tuple(c) for c in self.channels)
        if len(channels) != n:
            raise ValueError(f"Expected channels for {n} joints, got {len(channels)}")
        for j, chans in enumerate(channels):
            for c in chans:
                if c not in CHANNEL_NAMES:
                    raise ValueError(
                        f"Expected channel names from {CHANNEL_NAMES}, got {c!r} "
                        f"on joint {names[j]!r}"
                    )
            if len(set(chans)) != len(chans):
                raise ValueError(f"Expected each channel once on joint {names[j]!r}, got {chans}")
        esp = np.asarray(self.end_site_parents, dtype=np.intp).reshape(-1)
        eso = np.array(self.end_site_offsets, dtype=float).reshape(-1, 3)
        if eso.shape != (esp.size, 3):
            raise ValueError(
                f"Expected `end_site_offsets` to have shape ({esp.size}, 3), got {eso.shape}"
            )
        if esp.size and (esp.min() < 0 or esp.max() >= n):
            raise ValueError("Expected End Site parents to be joint indices")
        for arr in (parents, offsets, esp, eso):
            arr.setflags(write=False)
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "parents", parents)
        object.__setattr__(self, "offsets", offsets)
        object.__setattr__(self, "channels", channels)
        object.__setattr__(self, "end_site_parents", esp)
        object.__setattr__(self, "end_site_offsets", eso)
        object.__setattr__(self, "_index", {name: i for i, name in enumerate(names)})

    # ------------------------------------------------------------------ lookup
    @property
    def n_joints(self) -> int:
        """Number of joints."""
        return len(self.names)

    @property
    def n_channels(self) -> int:
        """Total number of animated channels (values per frame)."""
        return sum(len(c) for c in self.channels)

    @property
    def roots(self) -> np.ndarray:
        """Indices of the root joints, shape (n_roots,)."""
        return np.flatnonzero(self.parents < 0)

    def index(self, joint: str | int) -> int:
        """Index of a joint given by name or index.

        Raises
        ------
        KeyError
            If no joint has that name; the message lists near matches.
        """
        if isinstance(joint, (int, np.integer)):
            j = int(joint)
            if not -self.n_joints <= j < self.n_joints:
                raise IndexError(f"Expected a joint index below {self.n_joints}, got {j}")
            return j % self.n_joints
        try:
            return self._index[joint]  # type: ignore[attr-defined]
        except KeyError:
            low = str(joint).lower()
            near = [n for n in self.names if low in n.lower() or n.lower() in low]
            hint = f"; similar: {near}" if near else ""
            raise KeyError(f"No joint named {joint!r} in the skeleton{hint}") from None

    def __contains__(self, name: object) -> bool:
        return name in self._index  # type: ignore[attr-defined]

    def children(self, joint: str | int) -> list[int]:
        """Indices of a joint's children, in order."""
        j = self.index(joint)
        return [int(c) for c in np.flatnonzero(self.parents == j)]

    def ancestors(self, joint: str | int) -> list[int]:
        """Indices from the joint's parent up to its root."""
        j = self.parents[self.index(joint)]
        out = []
        while j >= 0:
            out.append(int(j))
            j = self.parents[j]
        return out

    def chain(self, start: str | int, end: str | int) -> list[int]:
        """Joint indices from `start` down to its descendant `end`, both included.

        Raises
        ------
        ValueError
            If `end` does not descend from `start`.
        """
        a, b = self.index(start), self.index(end)
        path = [b]
        while path[-1] != a:
            p = int(self.parents[path[-1]])
            if p < 0:
                raise ValueError(
                    f"Expected {self.names[b]!r} to descend from {self.names[a]!r}, it does not"
                )
            path.append(p)
        return path[::-1]

    def depth(self) -> np.ndarray:
        """Number of ancestors of each joint, shape (n_joints,)."""
        d = np.zeros(self.n_joints, dtype=np.intp)
        for j in range(self.n_joints):
            p = self.parents[j]
            d[j] = 0 if p < 0 else d[p] + 1
        return d

    def rotation_order(self, joint: str | int) -> str:
        """Axes of the joint's rotation channels in file order, e.g. ``"ZXY"``."""
        return "".join(c[0] for c in self.channels[self.index(joint)] if c.endswith("rotation"))

    def end_sites_of(self, joint: str | int) -> np.ndarray:
        """Offsets of the End Sites hanging from a joint, shape (k, 3)."""
        return self.end_site_offsets[self.end_site_parents == self.index(joint)]

    def with_offsets(
        self, offsets: np.ndarray, end_site_offsets: np.ndarray | None = None
    ) -> Skeleton:
        """A copy with new rest offsets (and End Site offsets)."""
        return Skeleton(
            self.names,
            self.parents,
            offsets,
            self.channels,
            self.end_site_parents,
            self.end_site_offsets if end_site_offsets is None else end_site_offsets,
        )

    def scaled(self, factor: float) -> Skeleton:
        """A copy with every offset multiplied by `factor`."""
        return self.with_offsets(self.offsets * factor, self.end_site_offsets * factor)

    def subtree(self, joint: str | int) -> list[int]:
        """The joint and all its descendants, in topological order."""
        j = self.index(joint)
        inside = np.zeros(self.n_joints, dtype=bool)
        inside[j] = True
        for k in range(j + 1, self.n_joints):
            p = self.parents[k]
            inside[k] = p >= 0 and inside[p]
        return [int(k) for k in np.flatnonzero(inside)]

    def __repr__(self) -> str:
        return (
            f"Skeleton({self.n_joints} joints, {len(self.roots)} root(s), "
            f"{self.n_channels} channels, {self.end_site_parents.size} End Sites)"
        )

    def equals(self, other: Skeleton, atol: float = 0.0) -> bool:
        """True if both skeletons have the same tree, channels and offsets (to `atol`)."""
        return (
            self.names == other.names
            and np.array_equal(self.parents, other.parents)
            and self.channels == other.channels
            and np.array_equal(self.end_site_parents, other.end_site_parents)
            and np.allclose(self.offsets, other.offsets, rtol=0, atol=atol)
            and np.allclose(self.end_site_offsets, other.end_site_offsets, rtol=0, atol=atol)
        )
