"""Build hook: copy the example scenes and sample takes into the wheel.

Everything else is declared in pyproject.toml. ``mocap_samples/`` stays the one source of
truth; the files matching ``romkit.examples.EXAMPLE_PATTERNS`` are copied into
``romkit/data/examples/`` of the build (never of the source tree), layout kept.
"""

from __future__ import annotations

import runpy
import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent


class build_py_with_examples(build_py):
    """`build_py` that also copies ``mocap_samples/`` examples into the package."""

    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):
            return  # an editable install reads mocap_samples/ in place
        patterns = runpy.run_path(str(HERE / "romkit" / "examples.py"))["EXAMPLE_PATTERNS"]
        src = HERE / "mocap_samples"
        dest = Path(self.build_lib) / "romkit" / "data" / "examples"
        n = 0
        for pattern in patterns:
            for path in sorted(src.glob(pattern)):
                target = dest / path.relative_to(src)
                target.parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(path, target)
                n += 1
        if n == 0:
            raise RuntimeError(f"no example files found under {src}")


setup(cmdclass={"build_py": build_py_with_examples})
