"""`romkit plot ...` and `romkit grasp --render/--plot-cost` write real pictures."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import REPO, SAMPLES, shared

from romkit.cli import main

mpimg = pytest.importorskip("matplotlib.image")


@pytest.fixture(scope="module")
def gl():
    from romkit.viz.render import opengl_available

    ok, why = opengl_available()
    if not ok:
        pytest.skip(f"no OpenGL for off-screen rendering: {why}")


def _picture(path):
    img = mpimg.imread(path)
    assert img.ndim == 3 and img.shape[0] > 100 and img.shape[1] > 100
    assert img[..., :3].std() > 0.05  # not blank
    return img


def test_plot_limits_of_the_default_model(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(REPO)  # the model's takes are given relative to the repository
    out = tmp_path / "limits.png"
    assert main(["plot", "limits", "romkit/data/default_rom.npz", "-o", str(out)]) == 0
    _picture(out)


def test_plot_rom_and_take(tmp_path, gl):
    rom, vol, take = tmp_path / "rom.png", tmp_path / "vol.png", tmp_path / "take.png"
    model = str(REPO / "romkit" / "data" / "default_rom.npz")
    assert main(["plot", "rom", model, "--joint", "shoulder", "-o", str(rom)]) == 0
    assert main(["plot", "rom", model, "--volume", "-o", str(vol)]) == 0
    assert main(["plot", "take", str(shared("optitrack/louise.bvh")), "--frame", "500",
                 "-o", str(take)]) == 0  # fmt: skip
    for p in (rom, vol, take):
        _picture(p)
    assert main(["plot", "rom", model, "--joint", "knee", "-o", str(rom)]) == 1


def test_grasp_render_and_cost_plot(tmp_path, gl):
    render, cost = tmp_path / "grasp.png", tmp_path / "cost.png"
    argv = ["grasp", str(SAMPLES / "scenes" / "mug.yaml"), "-o", str(tmp_path),
            "--render", str(render), "--plot-cost", str(cost)]  # fmt: skip
    assert main(argv) == 0
    img = _picture(render)
    red = (img[..., 0] > 0.6) & (img[..., 1] < 0.3) & (img[..., 2] < 0.3)
    assert red.sum() > 200  # the mug is drawn red
    _picture(cost)


def test_grasp_cost_plot_holds_the_solver_trace():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from romkit.scene import load_scene, solve_scene
    from romkit.viz import plots

    sol = solve_scene(load_scene(SAMPLES / "scenes" / "pen.yaml"))
    r = sol.best
    sel = r.search.trace_candidate == r.best
    tp, tc = r.search.trace_phi[:, sel][:, 0], r.search.trace_cost[:, sel][:, 0]
    phi = np.linspace(-np.pi, np.pi, 361)
    ax = plots.plot_swivel_cost(phi, {"a": np.zeros_like(phi)}, np.ones_like(phi), tp, tc)
    line = next(ln for ln in ax.get_lines() if ln.get_label() == "golden-section iterates")
    np.testing.assert_allclose(line.get_ydata(), tc)
    plt.close(ax.figure)
