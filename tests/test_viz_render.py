"""Off-screen pyvista renders of romkit.viz: PNG size, not blank, colours, scalar bars."""

import matplotlib

matplotlib.use("Agg")
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest

from romkit.grasp.primitives import Sphere
from romkit.rom import RomModel
from romkit.viz import opengl_available

SIZE = (320, 240)


@pytest.fixture(scope="module")
def gl():
    ok, why = opengl_available()
    if not ok:
        pytest.skip(f"no OpenGL on this machine at all ({why})")
    import pyvista as pv

    return pv


@pytest.fixture(scope="module")
def model():
    return RomModel.default()


def _png(path):
    img = mpimg.imread(path)  # floats in [0, 1], shape (h, w, 3 or 4)
    return (img[..., :3] * 255).round().astype(int)


def _scene():
    from romkit.viz import PoseScene, SwivelCircle

    sh = np.array([-0.2, 1.4, 0.0])
    el = sh + [-0.05, -0.27, 0.1]
    wr = el + [0.03, -0.05, 0.25]
    frames = np.tile(np.eye(4), (3, 1, 1))
    frames[:, :3, 3] = wr
    return PoseScene(
        sh,
        el,
        wr,
        wr + [0, 0, 0.08],
        object=Sphere(wr + [0.0, 0.0, 0.15], 0.06),
        swivel=SwivelCircle.from_arm(sh, el, wr),
        candidate_wrist_frames=frames,
        candidate_elbows=np.array([el, el + 0.02, el - 0.02]),
        finger_segments=np.array([[wr, wr + [0, 0, 0.1]]]),
    )


def test_swing_density_png(gl, model, tmp_path):
    from romkit.viz import plot_swing_density, save_png

    pl = plot_swing_density(
        model,
        data_directions=[[0, -1, 0], [0, 0, 1]],
        window_size=SIZE,
        resolution=60,
        n_quadrature=4000,
    )
    assert len(pl.scalar_bars) == 1
    path = save_png(pl, tmp_path / "swing.png")
    img = _png(path)
    assert img.shape[:2] == (SIZE[1], SIZE[0])
    assert img.std() > 20
    bar = img[int(0.25 * SIZE[1]) : int(0.75 * SIZE[1]), int(0.875 * SIZE[0])]
    assert bar.std() > 10  # the colour bar varies along its length
    pl.close()


def test_rom_volume_png(gl, model, tmp_path):
    from romkit.viz import plot_rom_volume, save_png

    pl = plot_rom_volume(model, resolution=24, window_size=SIZE)
    assert len(pl.scalar_bars) == 1
    img = _png(save_png(pl, tmp_path / "vol.png", window_size=(300, 200)))
    assert img.shape[:2] == (200, 300)
    assert img.std() > 20
    pl.close()


def test_pose_png_has_red_object(gl, tmp_path):
    from romkit.viz import plot_pose, save_png

    pl = plot_pose(_scene(), window_size=SIZE)
    img = _png(save_png(pl, tmp_path / "pose.png"))
    assert img.shape[:2] == (SIZE[1], SIZE[0])
    red = (img[..., 0] > 150) & (img[..., 1] < 80) & (img[..., 2] < 80)
    assert red.sum() > 200
    assert img.std() > 20
    pl.close()


def test_pose_from_take(gl, tmp_path):
    from romkit.io import read_bvh
    from romkit.viz import plot_pose, pose_scene_from_motion

    motion = read_bvh("mocap_samples/reach.bvh")
    scene = pose_scene_from_motion(motion, -1, "right")
    assert scene.skeleton_lines.shape[1:] == (2, 3)
    np.testing.assert_allclose(
        np.linalg.norm(scene.elbow - scene.swivel.center), scene.swivel.radius
    )
    pl = plot_pose(scene, window_size=SIZE)
    img = pl.screenshot(None, return_img=True)
    assert img.std() > 10
    pl.close()


def test_grasp_pictures_draw_every_object_and_the_skeleton(tmp_path):
    """The render's scene: other objects (the mug's counter), a skeleton body's bones at
    the grasp (result.bvh's last frame, so they reach the winning wrist)."""
    from romkit.grasp.primitives import Box
    from romkit.scene import load_scene, solve_scene
    from romkit.viz.figures import grasp_pose_scene

    scenes = Path(__file__).resolve().parents[1] / "mocap_samples" / "scenes"
    mug = grasp_pose_scene(solve_scene(load_scene(scenes / "mug.yaml")))
    (counter,) = mug.other_objects
    assert isinstance(counter, Box)
    np.testing.assert_allclose(counter.center, [-0.20, 0.475, 0.40])
    assert mug.skeleton_lines is None  # an anthropometric body: the torso stub
    sol = solve_scene(load_scene(scenes / "glass_skeleton.yaml"))
    glass = grasp_pose_scene(sol)
    ends = glass.skeleton_lines.reshape(-1, 3)
    assert glass.skeleton_lines.shape[0] == 18 + 5  # 19 joints, 1 root, 5 end sites
    assert np.linalg.norm(ends - sol.best.poses.position[sol.best.best], axis=1).min() < 1e-6


def test_pictures_print_no_vtk_noise(gl, tmp_path):
    """`romkit grasp --render` writes its picture and prints nothing on stderr (VTK's
    "bad X server connection" where there is no display)."""
    import subprocess
    import sys

    scene = Path(__file__).resolve().parents[1] / "mocap_samples" / "scenes" / "mug.yaml"
    png = tmp_path / "mug.png"
    r = subprocess.run(
        [sys.executable, "-m", "romkit.cli", "grasp", str(scene), "-o", str(tmp_path),
         "--render", str(png)],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
    assert "X server" not in r.stdout and "WARN|" not in r.stdout  # VTK log lines
    assert png.stat().st_size > 10_000


def test_candidates_are_off_by_default(gl):
    from romkit.viz import plot_pose

    with_c = plot_pose(_scene(), window_size=SIZE, show_candidates=True)
    without = plot_pose(_scene(), window_size=SIZE)
    assert len(with_c.renderer.actors) == len(without.renderer.actors) + 2  # elbows, triads
    with_c.close()
    without.close()
