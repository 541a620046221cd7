"""Generate the figures of docs/method.md. Run from the repository root:

    python docs/make_figures.py

Every figure is computed from romkit itself; nothing is drawn by hand.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from romkit.arm.costs import discomfort_cost
from romkit.arm.joint_limits import JointLimits
from romkit.io.atomic import atomic_write

OUT = Path(__file__).with_name("figures")


def discomfort_barriers(path: Path) -> Path:
    """The limit barrier of both discomfort presets across one joint's range."""
    limits = JointLimits(np.zeros(7), np.ones(7))
    p = np.linspace(0.0, 1.0, 2001)
    v = np.full((p.size, 7), 0.5)
    v[:, 3] = p  # sweep one angle over its whole range, the others mid-range
    neutral = np.full(7, 0.5)
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.4), constrained_layout=True)
    for ax, preset in zip(axes, ("seed", "marler2009"), strict=True):
        base = discomfort_cost(np.full((1, 7), 0.5), limits, neutral, preset=preset)[0]
        ax.plot(p, discomfort_cost(v, limits, neutral, preset=preset) - base, color="C0")
        ax.set_title(f"preset {preset!r}")
        ax.set_xlabel("position in the range, (v - lower) / (upper - lower)")
        ax.axvline(0, color="0.6", lw=0.8)
        ax.axvline(1, color="0.6", lw=0.8)
    axes[0].set_ylabel("discomfort minus its mid-range value")
    with atomic_write(path, "wb") as fh:
        fig.savefig(fh, format="png", dpi=110)
    plt.close(fig)
    return path


def main() -> None:
    OUT.mkdir(exist_ok=True)
    print(discomfort_barriers(OUT / "discomfort_presets.png"))


if __name__ == "__main__":
    main()
