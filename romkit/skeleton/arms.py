"""Find the arm chains of a skeleton: detected from its structure, or from a rig mapping.

`find_arms` and `find_arm` detect the arms from the rest (or calibration) pose's
geometry, as described in `romkit.skeleton.arm_detect`, which holds `ArmChain` and
the detection; an explicit mapping (docs/rigs.md, `MAPPING_ROLES`) always wins.
"""

from __future__ import annotations

import numpy as np

from romkit.io.hierarchy import Skeleton
from romkit.io.motion import Motion
from romkit.skeleton.arm_detect import ArmChain, _candidates, _points, _side_of

__all__ = ["ArmChain", "find_arm", "find_arms"]


def find_arms(
    skeleton: Skeleton,
    *,
    root: str | int | None = None,
    calibration=None,
    motion: Motion | None = None,
) -> list[ArmChain]:
    """Every arm chain detected in the skeleton (empty if it has none).

    Parameters
    ----------
    skeleton : Skeleton
    root : str or int, optional
        Restrict the search to one tree of a forest.
    calibration : Calibration, optional
        Pose whose geometry is used instead of the rest pose (see
        `romkit.skeleton.calibration`).
    motion : Motion, optional
        A take of the skeleton, to recognise twist joints by their motion.
    """
    r = None if root is None else skeleton.index(root)
    return _candidates(skeleton, r, _points(calibration), motion)


def find_arm(
    skeleton: Skeleton,
    side: str,
    *,
    mapping: dict[str, str] | None = None,
    root: str | int | None = None,
    calibration=None,
    motion: Motion | None = None,
) -> ArmChain:
    """The arm chain of one side.

    Parameters
    ----------
    skeleton : Skeleton
    side : {"left", "right"}
    mapping : dict, optional
        Explicit joint names for the roles ``"shoulder"``, ``"elbow"``,
        ``"wrist"`` (required) and ``"clavicle"``, ``"thorax"``, ``"hand"``,
        ``"hand_end"``, ``"twists"`` (optional; ``"twists"`` a list). Skips
        detection.
    root : str or int, optional
        Restrict the search to one tree of a forest.
    calibration : Calibration, optional
        Pose whose geometry is used instead of the rest pose.
    motion : Motion, optional
        A take of the skeleton, to recognise twist joints by their motion.

    Returns
    -------
    ArmChain

    Raises
    ------
    ValueError
        If no arm is found on that side, or several are (the message lists the
        candidates and how to choose with `mapping` or `root`), or a mapping names
        a joint the skeleton lacks or that cannot play its role.
    """
    if side not in ("left", "right"):
        raise ValueError(f"Expected `side` to be 'left' or 'right', got {side!r}")
    if mapping is not None:
        return _from_mapping(skeleton, side, mapping, _points(calibration), motion)
    arms = [
        a
        for a in find_arms(skeleton, root=root, calibration=calibration, motion=motion)
        if a.side == side
    ]
    if not arms:
        raise ValueError(
            f"No {side} arm found in the skeleton ({skeleton.n_joints} joints): no trunk "
            "branch with an upper arm and forearm of similar length. Give the joints in a "
            "rig file (--rig FILE, rig=...; see docs/rigs.md), or, if the rest pose has "
            "its limbs along one axis, a T/A-pose frame (--rest-frame N, rest_frame=...)."
        )
    if len(arms) > 1:
        listed = "; ".join(
            f"shoulder={skeleton.names[a.shoulder]!r}, elbow={skeleton.names[a.elbow]!r}, "
            f"wrist={skeleton.names[a.wrist]!r}"
            for a in arms
        )
        raise ValueError(
            f"Ambiguous {side} arm: {len(arms)} candidates ({listed}). Choose one with "
            "root=... or a rig file (--rig FILE, rig=...)."
        )
    return arms[0]


MAPPING_ROLES = ("thorax", "clavicle", "shoulder", "elbow", "wrist", "hand", "hand_end", "twists")


def _could_be(skeleton: Skeleton, side: str, role: str, name: str, detected) -> str:
    """The joints a mapped role could be: the detected one and similar names."""
    import difflib

    out = []
    if detected is not None:
        j = getattr(detected, "hand_joint" if role == "hand" else role, None)
        if isinstance(j, (int, np.integer)):
            out.append(skeleton.names[j])
    sided = [n for n in skeleton.names if _side_of(n) in (side, None)]
    out += difflib.get_close_matches(str(name), sided, n=4, cutoff=0.4)
    out = list(dict.fromkeys(out))
    return f"; it could be {', '.join(repr(n) for n in out)}" if out else ""


def _from_mapping(
    skeleton: Skeleton,
    side: str,
    mapping: dict,
    points: tuple[np.ndarray, np.ndarray] | None = None,
    motion: Motion | None = None,
) -> ArmChain:
    unknown = set(mapping) - set(MAPPING_ROLES)
    if unknown:
        raise ValueError(
            f"Expected {side} arm roles from {list(MAPPING_ROLES)}, got {sorted(unknown)}"
        )
    try:
        detected = [a for a in _candidates(skeleton, None, points, motion) if a.side == side]
    except ValueError:
        detected = []
    det = detected[0] if len(detected) == 1 else None
    missing = [k for k in ("shoulder", "elbow", "wrist") if not mapping.get(k)]
    if missing:
        hints = "; ".join(f"{k}{_could_be(skeleton, side, k, '', det)}" for k in missing)
        raise ValueError(f"Expected the {side} arm's mapping to name {missing} ({hints})")
    idx: dict[str, int] = {}
    for k, v in mapping.items():
        if v is None or k == "twists":
            continue
        if v not in skeleton:
            raise ValueError(
                f"{side}.{k}: no joint named {v!r} in the skeleton"
                f"{_could_be(skeleton, side, k, v, det)}"
            )
        idx[k] = skeleton.index(v)
    twists = []
    for v in mapping.get("twists") or ():
        if v not in skeleton:
            raise ValueError(
                f"{side}.twists: no joint named {v!r} in the skeleton"
                f"{_could_be(skeleton, side, 'twists', v, det)}"
            )
        twists.append(skeleton.index(v))

    def wrong(role: str, why: str) -> ValueError:
        return ValueError(
            f"{side}.{role}: {mapping[role]!r} {why}{_could_be(skeleton, side, role, '', det)}"
        )

    try:
        chain = skeleton.chain(idx["shoulder"], idx["wrist"])
    except ValueError:
        raise wrong(
            "wrist", f"does not descend from the shoulder {mapping['shoulder']!r}"
        ) from None
    if idx["elbow"] not in chain[1:-1]:
        raise wrong(
            "elbow",
            f"is not between the shoulder {mapping['shoulder']!r} and wrist {mapping['wrist']!r}",
        )
    if (
        "hand" in idx
        and idx["hand"] != idx["wrist"]
        and idx["wrist"] not in skeleton.ancestors(idx["hand"])
    ):
        raise wrong("hand", f"does not descend from the wrist {mapping['wrist']!r}")
    if "clavicle" in idx and idx["clavicle"] not in skeleton.ancestors(idx["shoulder"]):
        raise wrong("clavicle", f"is not above the shoulder {mapping['shoulder']!r}")
    same = det is not None and det.wrist == idx["wrist"] and det.shoulder == idx["shoulder"]
    if same and det is not None and "clavicle" not in idx and det.clavicle is not None:
        idx["clavicle"] = det.clavicle
    if same and det is not None and "thorax" not in idx:
        idx["thorax"] = det.thorax
    first = idx.get("clavicle", idx["shoulder"])
    thorax = idx.get("thorax", int(skeleton.parents[first]))
    if thorax < 0:
        raise ValueError(
            f"{side}: expected the arm to hang from a trunk joint, it starts at a root; "
            "name the thorax"
        )
    if "thorax" in idx and thorax not in skeleton.ancestors(first):
        raise wrong("thorax", f"is not above the arm's first joint {skeleton.names[first]!r}")
    hand = idx.get("hand")
    if same:
        assert det is not None  # `same` implies it
        hand = det.hand if hand is None else hand
        twists = twists or list(det.twists)
    hand_end, hand_es = idx.get("hand_end"), None
    if hand_end is None and same and det is not None and (hand is None or hand == det.hand):
        hand_end, hand_es = det.hand_end, det.hand_end_site
    return ArmChain(
        side,
        idx["shoulder"],
        idx["elbow"],
        idx["wrist"],
        idx.get("clavicle"),
        thorax,
        hand_end,
        hand_es,
        hand,
        tuple(twists),
    )
