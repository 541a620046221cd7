"""Lazy package exports (PEP 562): a package's names load their module on first use.

A package ``__init__`` keeps its literal ``__all__`` and names, for each submodule,
what it exports; ``import romkit.rom`` then costs nothing, and ``romkit.rom.RomModel``
(or ``from romkit.rom import RomModel``) imports only `romkit.rom.model` and what that
module needs. So every command imports only the modules it uses.
"""

from __future__ import annotations

import importlib
import warnings
from collections.abc import Callable, Mapping, Sequence
from typing import Any

__all__ = ["deprecated_name", "lazy_exports"]

#: The release that removes the deprecated old homes of moved modules and names.
REMOVED_IN = "0.3"


def deprecated_name(old: str, new: str) -> str:
    """The DeprecationWarning message for a name or module that moved from `old` to `new`.

    Parameters
    ----------
    old, new : str
        Dotted names, e.g. ``"romkit.grasp.solver.search_swivel"``.

    Returns
    -------
    str
    """
    return (
        f"{old} moved to {new} (docs/architecture.md); the old name is deprecated and "
        f"will be removed in romkit {REMOVED_IN}"
    )


def lazy_exports(
    package: str,
    namespace: dict[str, Any],
    where: Mapping[str, Sequence[str]],
    moved: Mapping[str, str] | None = None,
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """The module ``__getattr__`` and ``__dir__`` of a package with lazy exports.

    Parameters
    ----------
    package : str
        The package's name (its ``__name__``).
    namespace : dict
        The package's ``globals()``; a name, once loaded, is cached there.
    where : mapping of str to sequence of str
        For each submodule (relative name, e.g. ``"model"``, or an absolute module
        name of a lower layer, e.g. ``"romkit.arm.joint_limits"``), the names it exports.
    moved : mapping of str to str, optional
        Names that moved to another package: name -> absolute module name of the new
        home. They still resolve, with a DeprecationWarning naming the new home, and
        are not listed by ``dir`` (they left `__all__`).

    Returns
    -------
    getattr, dir : callable
        Assign them to the package's ``__getattr__`` and ``__dir__``.
    """
    owner = {name: module for module, names in where.items() for name in names}
    moved = dict(moved or {})

    def __getattr__(name: str) -> Any:
        if name in moved:
            warnings.warn(
                deprecated_name(f"{package}.{name}", f"{moved[name]}.{name}"),
                DeprecationWarning,
                stacklevel=2,
            )
            return getattr(importlib.import_module(moved[name]), name)
        try:
            module = owner[name]
        except KeyError:
            raise AttributeError(f"module {package!r} has no attribute {name!r}") from None
        full = module if module.startswith("romkit.") else f"{package}.{module}"
        value = getattr(importlib.import_module(full), name)
        namespace[name] = value
        return value

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(owner))

    return __getattr__, __dir__
