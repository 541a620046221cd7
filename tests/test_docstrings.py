"""numpydoc sections on the public API: every function and class a module lists in
``__all__`` (where it is defined), and their classes' public methods.

Required: a docstring with a summary (GL08, SS01), every parameter documented and none
unknown (PR01, PR02), a Returns / Yields section when something is returned (RT01, YD01).
Not required, as a matter of the project's style: an extended summary, See Also and
Examples (ES01, SA01, EX01: optional sections); the summary on the first line and as a
noun phrase (GL01, SS05: PEP 257 one-line summaries, "The argument parser of ...");
punctuation and capitalisation of descriptions (SS03, PR08, PR09, RT02, RT05 ...).

Objects written before this test that still lack sections are listed in
``numpydoc_todo.txt``; the list may only shrink (a listed object that passes, or no
longer exists, must be removed from it).
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
from pathlib import Path

import pytest

import romkit

numpydoc_validate = pytest.importorskip("numpydoc.validate")

REQUIRED = {"GL08", "SS01", "PR01", "PR02", "RT01", "YD01"}
TODO = Path(__file__).with_name("numpydoc_todo.txt")


def public_objects() -> list[str]:
    names = []
    for info in pkgutil.walk_packages(romkit.__path__, "romkit."):
        if info.name.endswith("__main__"):
            continue
        mod = importlib.import_module(info.name)
        for name in getattr(mod, "__all__", []):
            obj = getattr(mod, name)
            if not (inspect.isfunction(obj) or inspect.isclass(obj)):
                continue
            if obj.__module__ != mod.__name__:  # re-exported: checked where defined
                continue
            names.append(f"{mod.__name__}.{name}")
            if inspect.isclass(obj):
                for key, value in vars(obj).items():
                    if not key.startswith("_") and (
                        inspect.isfunction(value) or isinstance(value, (classmethod, staticmethod))
                    ):
                        names.append(f"{mod.__name__}.{name}.{key}")
    return names


def test_public_api_has_numpydoc_sections():
    objects = public_objects()
    assert len(objects) > 300  # the walk found the package
    failing = {}
    for name in objects:
        codes = sorted({c for c, _ in numpydoc_validate.validate(name)["errors"]} & REQUIRED)
        if codes:
            failing[name] = codes
    todo = {line.strip() for line in TODO.read_text(encoding="utf-8").splitlines()}
    todo.discard("")
    new = {k: v for k, v in failing.items() if k not in todo}
    assert not new, f"public objects without numpydoc sections: {new}"
    done = sorted(todo - set(failing))
    assert not done, f"these pass (or are gone) now; remove them from {TODO.name}: {done}"
