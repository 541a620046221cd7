"""The example scenes and sample takes, as shipped in the wheel (or in a checkout).

The one source of truth is the repository's ``mocap_samples/`` folder: building the wheel
copies the files matching `EXAMPLE_PATTERNS` into the package (``romkit/data/examples/``,
see ``setup.py``), keeping their layout, so a scene's relative paths (the glass scene's
``../reach.bvh``) hold in the copy. In an editable install, or when running from the
checkout, the files are read from ``mocap_samples/`` itself.

This module imports only the standard library at import time: ``setup.py`` reads
`EXAMPLE_PATTERNS` from it before romkit's dependencies are installed.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["EXAMPLE_PATTERNS", "copy_examples", "example_files", "examples_root", "find_example"]

#: Files of ``mocap_samples/`` that are examples, as glob patterns relative to it.
EXAMPLE_PATTERNS = ("*.bvh", "*.truth.json", "scenes/*.yaml")

_PACKAGED = Path(__file__).resolve().parent / "data" / "examples"
_CHECKOUT = Path(__file__).resolve().parent.parent / "mocap_samples"


def examples_root() -> Path:
    """The folder holding the examples.

    Returns
    -------
    Path
        ``romkit/data/examples`` in an installed wheel, else ``mocap_samples`` of the
        checkout romkit runs from.

    Raises
    ------
    FileNotFoundError
        Neither exists (a broken install).
    """
    for root in (_PACKAGED, _CHECKOUT):
        if (root / "scenes").is_dir():
            return root
    raise FileNotFoundError(
        f"romkit's examples are missing: expected {_PACKAGED} (installed wheel) or "
        f"{_CHECKOUT} (checkout)"
    )


def example_files(root: str | os.PathLike | None = None) -> list[Path]:
    """The example files, relative to the examples folder, sorted.

    Parameters
    ----------
    root : str or path-like, optional
        The folder to list (default `examples_root`).

    Returns
    -------
    list of Path
        Relative paths such as ``scenes/mug.yaml`` and ``reach.bvh``.
    """
    base = Path(root) if root is not None else examples_root()
    found = {p.relative_to(base) for pat in EXAMPLE_PATTERNS for p in base.glob(pat)}
    return sorted(p for p in found if (base / p).is_file())


def find_example(name: str) -> Path:
    """The path of an example scene by name.

    Parameters
    ----------
    name : str
        A scene's file name without ``.yaml`` (``"mug"``, ``"glass_skeleton"``).

    Returns
    -------
    Path
        The scene file inside `examples_root`.

    Raises
    ------
    ValueError
        No scene has that name; the message lists those that exist.
    """
    root = examples_root()
    path = root / "scenes" / f"{name}.yaml"
    if not path.is_file():
        names = sorted(p.stem for p in (root / "scenes").glob("*.yaml"))
        raise ValueError(f"Expected an example scene name, one of {names}, got {name!r}")
    return path


def copy_examples(
    directory: str | os.PathLike, force: bool = False
) -> tuple[list[Path], list[Path]]:
    """Copy the examples into `directory`, keeping existing files unless `force`.

    Each file is written atomically (a temporary file, then a rename); only regular files
    are replaced, and only with `force`.

    Parameters
    ----------
    directory : str or path-like
        Where to copy (created if missing, with its parents).
    force : bool
        Overwrite existing regular files.

    Returns
    -------
    written : list of Path
        The files copied.
    kept : list of Path
        The files that already existed and were left alone.

    Raises
    ------
    FileExistsError
        `directory`, or a path to copy to, exists and is not what it must be (a folder
        for `directory`, a regular file for a file), even with `force`.
    """
    from romkit.io.atomic import atomic_write

    src = examples_root()
    dest = Path(directory)
    if dest.exists() and not dest.is_dir():
        raise FileExistsError(f"{dest}: expected a folder, got a file")
    written: list[Path] = []
    kept: list[Path] = []
    for rel in example_files(src):
        target = dest / rel
        if target.exists() or target.is_symlink():
            if target.is_symlink() or not target.is_file():
                raise FileExistsError(f"{target}: exists and is not a regular file; not replaced")
            if not force:
                kept.append(target)
                continue
        target.parent.mkdir(parents=True, exist_ok=True)
        with atomic_write(target, "wb") as fh:
            fh.write((src / rel).read_bytes())
        written.append(target)
    return written, kept
