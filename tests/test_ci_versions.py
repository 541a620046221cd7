"""The declared version ranges: ci/constraints-min.txt pins every lower bound of pyproject.toml."""

from __future__ import annotations

import re

import pytest
from conftest import REPO

tomllib = pytest.importorskip("tomllib")  # Python 3.11+


def _name(s: str) -> str:
    return re.sub(r"[-_.]+", "-", s).lower()


def _version(v: str) -> str:
    """``1.24.0`` and ``1.24`` are the same release."""
    while v.endswith(".0") and v.count(".") > 0:
        v = v[:-2]
    return v


def _requirements() -> list[str]:
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    reqs = list(project["dependencies"])
    for extra in project.get("optional-dependencies", {}).values():
        reqs += extra
    return [r for r in reqs if not r.startswith("romkit")]  # an extra naming another


def test_every_requirement_has_a_lower_bound_pinned_in_the_min_constraints():
    pins = {}
    for line in (REPO / "ci" / "constraints-min.txt").read_text().splitlines():
        line = line.split("#")[0].strip()
        if line:
            name, _, version = line.partition("==")
            assert version, f"ci/constraints-min.txt: expected NAME==VERSION, got {line!r}"
            pins[_name(name)] = _version(version.strip())
    reqs = _requirements()
    assert reqs
    for req in reqs:
        m = re.match(r"^([A-Za-z0-9_.-]+)(\[[^\]]*\])?\s*>=\s*([0-9][^,;\s]*)", req)
        assert m, f"pyproject.toml: expected {req!r} to have a lower bound (NAME>=X)"
        name, low = _name(m.group(1)), m.group(3)
        assert pins.get(name) == _version(low), (
            f"ci/constraints-min.txt: expected {m.group(1)}=={low} (the lower bound of {req!r} "
            f"in pyproject.toml), got {pins.get(name)!r}"
        )
