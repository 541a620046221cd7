"""Generate the pictures of docs/pictures.md. Run from the repository root:

    python docs/make_pictures.py

Every picture is computed by `romkit.viz` from the default model (`RomModel.default()`)
and the sample takes in mocap_samples/; off-screen rendering needs no display.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from romkit.arm.take import arm_angles_from_motion
from romkit.io import read_bvh
from romkit.io.atomic import atomic_write
from romkit.rom import RomModel
from romkit.rom.features import arm_joint_quaternions
from romkit.viz import (
    plot_limits,
    plot_pose,
    plot_rom_volume,
    plot_swing_density,
    pose_scene_from_motion,
    save_png,
    swing_directions,
)

ROOT = Path(__file__).resolve().parents[1]
OUT = Path(__file__).with_name("figures")
SAMPLES = ROOT / "mocap_samples"
WINDOW = (900, 680)


def _savefig(fig, path: Path) -> Path:
    with atomic_write(path, "wb") as fh:
        fig.savefig(fh, format="png", dpi=110)
    plt.close(fig)
    return path


def swing_density(model: RomModel, path: Path) -> Path:
    """The shoulder's swing density on the sphere with the data of a synthetic take."""
    motion = read_bvh(SAMPLES / "synth_arm_a.bvh")
    q = arm_joint_quaternions(motion, "right")["shoulder"]
    pl = plot_swing_density(model, "shoulder", data_directions=swing_directions(q),
                            window_size=WINDOW)  # fmt: skip
    out = save_png(pl, path)
    pl.close()
    return out


def rom_volume(model: RomModel, path: Path) -> Path:
    """The shoulder's swing-twist density in rotation-vector space, cut."""
    pl = plot_rom_volume(model, "shoulder", window_size=WINDOW)
    out = save_png(pl, path)
    pl.close()
    return out


def take_pose(path: Path) -> Path:
    """The sample reach take at its farthest forward reach."""
    motion = read_bvh(SAMPLES / "reach.bvh")
    scene0 = pose_scene_from_motion(motion, 0, "right")
    wrists = [pose_scene_from_motion(motion, f, "right", skeleton=False).wrist
              for f in range(0, motion.n_frames, 10)]  # fmt: skip
    reach = np.array([np.linalg.norm(w - scene0.shoulder) for w in wrists])
    frame = int(np.argmax(reach)) * 10
    scene = pose_scene_from_motion(motion, frame, "right")
    scene.title = f"mocap_samples/reach.bvh, frame {frame}, right arm"
    pl = plot_pose(scene, window_size=WINDOW)
    out = save_png(pl, path)
    pl.close()
    return out


def limits(model: RomModel, path: Path) -> Path:
    """Per-DOF histograms of a synthetic take, the learnt limits and JARM 1995."""
    angles = arm_angles_from_motion(read_bvh(SAMPLES / "synth_arm_a.bvh"), "right")
    fig, _ = plot_limits(angles, model.limits)
    fig.suptitle("synth_arm_a.bvh (right arm) against the default model's learnt limits")
    return _savefig(fig, path)


def grasp_pictures(render_path: Path, cost_path: Path) -> tuple[Path, Path]:
    """The mug scene's winning grasp posture and its cost along the swivel circle."""
    from romkit.scene import load_scene, solve_scene
    from romkit.viz.figures import write_grasp_cost_plot, write_grasp_render

    scene = load_scene(Path(__file__).resolve().parents[1] / "mocap_samples/scenes/mug.yaml")
    solution = solve_scene(scene)
    return write_grasp_render(solution, render_path), write_grasp_cost_plot(solution, cost_path)


def main() -> None:
    OUT.mkdir(exist_ok=True)
    model = RomModel.default()
    print(swing_density(model, OUT / "rom_shoulder_swing.png"))
    print(rom_volume(model, OUT / "rom_shoulder_volume.png"))
    print(take_pose(OUT / "pose_reach.png"))
    print(limits(model, OUT / "limits_synth_a.png"))
    for p in grasp_pictures(OUT / "grasp_mug.png", OUT / "grasp_mug_cost.png"):
        print(p)


if __name__ == "__main__":
    main()
