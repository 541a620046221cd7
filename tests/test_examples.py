"""romkit examples: the packaged examples, copied without clobbering."""

from __future__ import annotations

import pytest

from romkit.examples import copy_examples, example_files, examples_root, find_example


def test_examples_hold_every_scene_and_the_takes_they_name():
    files = {p.as_posix() for p in example_files()}
    assert {"scenes/mug.yaml", "scenes/glass_skeleton.yaml", "reach.bvh"} <= files
    # the glass scene's skeleton is ../reach.bvh relative to it
    assert "skeleton: ../reach.bvh" in find_example("glass_skeleton").read_text()
    with pytest.raises(ValueError, match="mug"):
        find_example("no_such_scene")


def test_copy_keeps_existing_files_unless_forced(tmp_path):
    root = examples_root()
    written, kept = copy_examples(tmp_path / "ex")
    assert kept == [] and len(written) == len(example_files())
    for path in written:
        rel = path.relative_to(tmp_path / "ex")
        assert path.read_bytes() == (root / rel).read_bytes()
    mug = tmp_path / "ex" / "scenes" / "mug.yaml"
    mug.write_text("mine")
    written, kept = copy_examples(tmp_path / "ex")
    assert written == [] and mug in kept and mug.read_text() == "mine"
    written, _ = copy_examples(tmp_path / "ex", force=True)
    assert mug in written and mug.read_bytes() == (root / "scenes" / "mug.yaml").read_bytes()


def test_copy_never_replaces_what_is_not_a_regular_file(tmp_path):
    (tmp_path / "ex" / "scenes").mkdir(parents=True)
    target = tmp_path / "elsewhere.yaml"
    target.write_text("keep")
    (tmp_path / "ex" / "scenes" / "mug.yaml").symlink_to(target)
    with pytest.raises(FileExistsError, match="not a regular file"):
        copy_examples(tmp_path / "ex", force=True)
    assert target.read_text() == "keep"
    (tmp_path / "file").write_text("x")
    with pytest.raises(FileExistsError, match="expected a folder"):
        copy_examples(tmp_path / "file")
