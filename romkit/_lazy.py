"""Lazy package exports (PEP 562): a package's names load their module on first use.

A package ``__init__`` keeps its literal ``__all__`` and names, for each submodule,
what it exports; ``import romkit.rom`` then costs nothing, and ``romkit.rom.RomModel``
(or ``from romkit.rom import RomModel``) imports only `romkit.rom.model` and what that
module needs. So every command imports only the modules it uses.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping, Sequence
from typing import Any

__all__ = ["lazy_exports"]


def lazy_exports(
    package: str, namespace: dict[str, Any], where: Mapping[str, Sequence[str]]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """The module ``__getattr__`` and ``__dir__`` of a package with lazy exports.

    Parameters
    ----------
    package : str
        The package's name (its ``__name__``).
    namespace : dict
        The package's ``globals()``; a name, once loaded, is cached there.
    where : mapping of str to sequence of str
        For each submodule (relative name, e.g. ``"model"``), the names it exports.

    Returns
    -------
    getattr, dir : callable
        Assign them to the package's ``__getattr__`` and ``__dir__``.
    """
    owner = {name: module for module, names in where.items() for name in names}

    def __getattr__(name: str) -> Any:
        try:
            module = owner[name]
        except KeyError:
            raise AttributeError(f"module {package!r} has no attribute {name!r}") from None
        value = getattr(importlib.import_module(f"{package}.{module}"), name)
        namespace[name] = value
        return value

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(owner))

    return __getattr__, __dir__
