"""Each command imports only what it uses (checked in a fresh interpreter)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("emcee", "scipy.stats", "scipy.optimize", "pyvista", "matplotlib", "sklearn")

_PROBE = """
import contextlib, io, json, sys
from romkit.cli import main
with contextlib.redirect_stdout(io.StringIO()):
    status = main(sys.argv[1:])
print(json.dumps({"status": status, "modules": sorted(sys.modules)}))
"""


def _modules(*argv: str) -> set[str]:
    out = subprocess.run(
        [sys.executable, "-c", _PROBE, *argv], capture_output=True, text=True, check=True
    )
    got = json.loads(out.stdout.strip().splitlines()[-1])
    assert got["status"] in (0, 2), out.stderr
    return set(got["modules"])


def _loaded(modules: set[str], name: str) -> bool:
    return name in modules or any(m.startswith(name + ".") for m in modules)


def test_info_imports_no_scipy_spatial():
    mods = _modules("info", str(ROOT / "mocap_samples" / "reach.bvh"))
    assert "romkit.io.bvh" in mods  # it did read the take
    for name in ("scipy.spatial", "scipy.stats", "emcee", "romkit.rom", "romkit.arm"):
        assert not _loaded(mods, name), name


def test_grasp_without_pictures_imports_no_fitting_or_plotting(tmp_path):
    mods = _modules(
        "grasp", str(ROOT / "mocap_samples" / "scenes" / "mug.yaml"), "-o", str(tmp_path)
    )
    assert (tmp_path / "result.json").is_file()
    assert "romkit.grasp.closing" in mods
    for name in ("emcee", "pyvista", "matplotlib", "romkit.viz", "romkit.rom.fitting", "tqdm"):
        assert not _loaded(mods, name), name


def test_grasp_without_pictures_imports_no_scipy_stats_or_sklearn(tmp_path):
    mods = _modules(
        "grasp", str(ROOT / "mocap_samples" / "scenes" / "mug.yaml"), "-o", str(tmp_path)
    )
    for name in HEAVY:
        assert not _loaded(mods, name), name


def test_fit_imports_no_sklearn_and_its_model_builds_estimators_on_demand(tmp_path):
    """`romkit fit` goes through numpy-only code; the estimators come when asked for."""
    out = tmp_path / "m.npz"
    mods = _modules("fit", str(ROOT / "mocap_samples" / "reach.bvh"), "-o", str(out),
                    "--no-limits", "-q")  # fmt: skip
    assert out.is_file() and "romkit.rom.density_fit" in mods
    for name in ("sklearn", "scipy.stats", "emcee", "romkit.rom.density", "romkit.rom.kernels"):
        assert not _loaded(mods, name), name
    from romkit.rom import RomModel

    model = RomModel.load(out)
    d = model.densities_["shoulder"]
    assert type(d).__name__ == "SwingTwistDensity" and d.bandwidth_ > 0
    assert d.bandwidth_ == model.density_params("shoulder")["bandwidth_"]


@pytest.mark.parametrize(
    "stmt", ["import romkit.io", "import romkit.skeleton", "import romkit.rom"]
)
def test_package_import_is_light(stmt):
    code = f"{stmt}; import sys, json; print(json.dumps(sorted(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    mods = set(json.loads(out.stdout))
    for name in ("scipy.spatial", "scipy.stats", "emcee"):
        assert not _loaded(mods, name), (stmt, name)


def test_lazy_exports_resolve():
    import romkit.arm
    import romkit.grasp
    import romkit.io
    import romkit.rom
    import romkit.skeleton
    import romkit.synth

    for pkg in (romkit.arm, romkit.grasp, romkit.io, romkit.rom, romkit.skeleton, romkit.synth):
        exported = {n for names in pkg._WHERE.values() for n in names}
        assert exported <= set(pkg.__all__), pkg.__name__
        for name in pkg.__all__:
            assert getattr(pkg, name) is not None, (pkg.__name__, name)
        assert set(pkg.__all__) <= set(dir(pkg))
        with pytest.raises(AttributeError, match="has no attribute 'nope'"):
            pkg.nope  # noqa: B018
    # the motion's rotation still works, importing scipy only then
    from romkit.io import read_bvh

    motion = read_bvh(ROOT / "mocap_samples" / "reach.bvh")
    assert len(motion.rotation(0)) == motion.n_frames
