"""The environment whole commands are timed in: as an installed romkit runs.

An installed package has its modules compiled to bytecode (pip does it on install;
an editable install writes ``__pycache__`` on first import). With
``PYTHONDONTWRITEBYTECODE`` set (as in some sandboxes and CI images) every run of a
command would compile romkit's ~100 modules from source again, a cost no user pays
(it was ~0.3 CPU-s of ``romkit grasp``). So the commands run with that variable unset
and ``PYTHONPYCACHEPREFIX`` pointing at a cache outside the repository; the scripts run
each command once before timing it, which fills the cache.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["command_env"]


def command_env() -> dict[str, str]:
    """``os.environ`` with bytecode caching on, in a temporary-directory cache."""
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["PYTHONPYCACHEPREFIX"] = str(Path(tempfile.gettempdir()) / "romkit-bench-pycache")
    return env
