"""The regression corpus of malformed inputs: each gives romkit's own error naming the file.

Text cases are committed under ``tests/corpus/`` (written by ``make_corpus.py``); the
binary ROM model cases are generated into a temporary directory by ``make_models.py``.
"""

from __future__ import annotations

import json
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO, SAMPLES

from romkit.cli import main
from romkit.errors import MocapParseError
from romkit.io import read_bvh
from romkit.io.reader import read_motion
from romkit.rom import RomModel, RomModelFileError
from romkit.rom.fitting import fit_takes
from romkit.scene.model import SceneError, load_scene
from romkit.skeleton import forward_kinematics

CORPUS = REPO / "tests" / "corpus"
sys.path.insert(0, str(CORPUS))
import make_corpus  # noqa: E402
import make_models  # noqa: E402

CASES = make_corpus.cases()


def _read(rel: str):
    p = CORPUS / rel
    kind = rel.split("/")[0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if kind == "bvh":
            return read_bvh(p)
        if kind == "asf":
            return read_motion(p, CORPUS / "base" / "base.amc")
        if kind == "amc":
            return read_motion(CORPUS / "base" / "base.asf", p)
        return load_scene(p)


def test_committed_corpus_is_what_the_script_writes():
    for rel, (text, _) in CASES.items():
        data = (CORPUS / rel).read_bytes()
        assert data == (text if isinstance(text, bytes) else text.encode()), rel
    for name, text in make_corpus.fit_takes_text().items():
        assert (CORPUS / "fit" / f"{name}.bvh").read_text() == text
    assert len(CASES) >= 60


def test_bases_are_valid():
    assert read_bvh(CORPUS / "base" / "base.bvh").n_frames == 5
    m = read_motion(CORPUS / "base" / "base.asf", CORPUS / "base" / "base.amc")
    assert m.n_frames == 2
    assert load_scene(CORPUS / "base" / "base.yaml").solver.scan == 72


@pytest.mark.parametrize("rel", sorted(CASES))
def test_corpus_file_gives_a_clear_error(rel):
    fragment = CASES[rel][1]
    path = str(CORPUS / rel)
    if fragment is None:  # a valid file that stresses the reader
        m = _read(rel)
        assert np.isfinite(forward_kinematics(m).positions).all()
        return
    error = SceneError if rel.startswith("scene/") else MocapParseError
    with pytest.raises(error) as info:
        _read(rel)
    msg = str(info.value)
    assert fragment in msg
    if error is SceneError:
        # Every problem on its own line, each naming the file; a key path or a line.
        assert all(line.startswith(f"{path}: ") for line in msg.splitlines())
        whole_file = ("line ", "bytes", "expected a mapping of scene keys")
        assert info.value.key or any(w in msg for w in whole_file)
    else:
        assert msg.startswith(f"{path}, line ") or msg.startswith(f"{path}: ")
        assert info.value.path == path
        assert info.value.line is not None or rel == "bvh/empty.bvh"


@pytest.mark.parametrize("name", sorted(make_corpus.FIT_CASES))
def test_unfittable_takes_fail_clearly(name):
    path = CORPUS / "fit" / f"{name}.bvh"
    assert read_bvh(path).n_frames in (1, 2, 40)  # each reads fine
    with pytest.raises(ValueError) as info:
        fit_takes([path], limits=False)
    msg = str(info.value)
    assert msg.startswith(f"{path}: {make_corpus.FIT_CASES[name]}")
    assert "`" not in msg  # no internal parameter name


def test_score_of_a_skeleton_alone_is_an_error(capsys):
    asf = CORPUS / "base" / "base.asf"
    assert main(["score", str(asf)]) == 1
    err = capsys.readouterr()
    assert f"{asf}: no frames to score" in err.err
    assert "nan" not in err.out.lower()


# ------------------------------------------------------------------------ models
@pytest.fixture(scope="module")
def models(tmp_path_factory) -> dict[str, Path]:
    out = tmp_path_factory.mktemp("models")
    base = make_models.base_model_bytes()
    (out / "valid.npz").write_bytes(base)
    paths = {}
    for name, data in make_models.malformed_models(base).items():
        paths[name] = out / f"{name}.npz"
        paths[name].write_bytes(data)
    return paths


def test_valid_base_model_loads(models):
    m = RomModel.load(next(iter(models.values())).parent / "valid.npz")
    assert m.joints == ("shoulder",) and m.limits is not None
    d = m.densities(np.radians([[30.0, 40.0, 0.0, 60.0, 0.0, 0.0, 0.0]]))
    assert d.shape == (1, 1) and np.isfinite(d).all() and d[0, 0] > 0


def test_every_malformed_model_is_a_model_file_error(models):
    assert len(models) >= 50
    for name, path in models.items():
        with pytest.raises(RomModelFileError) as info:
            RomModel.load(path)
        msg = str(info.value)
        assert msg.startswith(f"{path}: "), name
        assert len(msg) > len(str(path)) + 10, name


@pytest.mark.parametrize(
    ("name", "fragment"),
    [
        ("version_true", "version true is not supported"),
        ("table_all_nan", "NaN values in the log density table"),
        ("header_deep", "corrupted model header"),
        ("grid_huge", "joints.shoulder.grid"),
        ("huge_declared_npy", "expected shape (4, 5, 5)"),
        ("huge_declared_zip", "more than a model may"),
        ("table_object", "object arrays are refused"),
        ("bitflip_table", "not a readable romkit ROM model"),
        ("not_zip", "not a complete zip archive"),
    ],
)
def test_model_errors_say_what_is_wrong(models, name, fragment):
    with pytest.raises(RomModelFileError, match=None) as info:
        RomModel.load(models[name])
    assert fragment in str(info.value)


@pytest.mark.parametrize(
    "argv",
    [
        ["score", str(SAMPLES / "reach.bvh"), "--rom", "{}"],
        ["grasp", str(SAMPLES / "scenes" / "mug.yaml"), "--rom", "{}", "-o", "{out}"],
        ["plot", "rom", "{}", "-o", "{out}/rom.png"],
        ["plot", "limits", "{}", "-o", "{out}/limits.png"],
    ],
    ids=["score", "grasp", "plot-rom", "plot-limits"],
)
def test_commands_report_malformed_models(models, argv, capsys, tmp_path):
    for name in ("not_zip", "bitflip_table", "table_all_nan", "version_true", "npy_not_npz"):
        args = [a.format(models[name], out=tmp_path) for a in argv]
        assert main(args) == 1, name
        err = capsys.readouterr().err
        assert f"error: {models[name]}: " in err, name
        assert "allow_pickle" not in err and "Traceback" not in err
    assert not any(tmp_path.iterdir())


def test_zip_bombs_are_refused_quickly_in_little_memory(tmp_path):
    base = make_models.base_model_bytes()
    paths = []
    for honest in (True, False):
        p = tmp_path / f"bomb_{honest}.npz"
        p.write_bytes(make_models.zip_bomb(base, honest))
        assert p.stat().st_size < 5 * 2**20
        paths.append(str(p))
    code = (
        "import json, resource, sys\n"
        "from romkit.rom import RomModel, RomModelFileError\n"
        "out = []\n"
        "for p in sys.argv[1:]:\n"
        "    try:\n"
        "        RomModel.load(p)\n"
        "    except RomModelFileError as e:\n"
        "        out.append(str(e))\n"
        # VmHWM is this process's own peak (ru_maxrss may carry the forking parent's
        # peak across exec on Linux, so a large pytest process would count).
        "try:\n"
        "    rss = next(int(ln.split()[1]) for ln in open('/proc/self/status')\n"
        "               if ln.startswith('VmHWM:'))\n"
        "except OSError:\n"
        "    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss\n"
        "print(json.dumps({'errors': out, 'max_rss_kib': rss}))\n"
    )
    # A generous safety net (not a timing assertion): 120 s, 1 GiB.
    run = subprocess.run(
        [sys.executable, "-c", code, *paths], capture_output=True, text=True, timeout=120
    )
    assert run.returncode == 0, run.stderr
    res = json.loads(run.stdout)
    assert len(res["errors"]) == 2
    assert "more than a model may" in res["errors"][0]
    assert res["errors"][1].startswith(f"{paths[1]}: ")
    assert res["max_rss_kib"] < 2**20
