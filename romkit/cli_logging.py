"""Messages of the `romkit` command line: romkit loggers to stderr, prefixed with the command."""

from __future__ import annotations

import argparse
import logging
import sys

__all__ = ["configure_logging"]


class _Formatter(logging.Formatter):
    """``romkit COMMAND: [error: ]message``."""

    def __init__(self, command: str) -> None:
        super().__init__()
        self.command = command

    def format(self, record: logging.LogRecord) -> str:
        kind = "error: " if record.levelno >= logging.ERROR else ""
        return f"romkit {self.command}: {kind}{record.getMessage()}"


def configure_logging(args: argparse.Namespace) -> None:
    """Messages of every romkit logger to stderr, prefixed with the command.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments: ``command`` (and ``what`` for ``plot``) name the
        prefix; ``verbose`` (a count) and ``quiet`` set the level.
    """
    verbose, quiet = getattr(args, "verbose", 0), getattr(args, "quiet", False)
    if quiet:
        level = logging.ERROR
    else:
        level = (logging.WARNING, logging.INFO, logging.DEBUG)[min(verbose, 2)]
    command = " ".join(x for x in (args.command, getattr(args, "what", None)) if x)
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(_Formatter(command))
    handler.set_name("romkit.cli")
    root = logging.getLogger("romkit")
    for old in [h for h in root.handlers if h.get_name() == "romkit.cli"]:
        root.removeHandler(old)
    root.addHandler(handler)
    root.setLevel(level)
    root.propagate = False
