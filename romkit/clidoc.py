"""docs/cli.md, generated from the command-line parser (so it cannot drift from it)."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from romkit.cli import build_parser

__all__ = ["cli_markdown", "main"]

_WIDTH = "100"


def _subparsers(parser: argparse.ArgumentParser):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action.choices
    return {}


def cli_markdown() -> str:
    """Every command's ``--help``, as a Markdown page.

    Returns
    -------
    str
        The page (docs/cli.md).
    """
    old = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = _WIDTH  # argparse wraps to this width
    try:
        parser = build_parser()
        parts = [
            "# Command line\n",
            "Generated from the parser by `python -m romkit.clidoc`; a test checks it.\n",
            "```text\n" + parser.format_help().rstrip() + "\n```\n",
        ]
        for name, sub in _subparsers(parser).items():
            parts.append(f"## `romkit {name}`\n")
            parts.append("```text\n" + sub.format_help().rstrip() + "\n```\n")
            for sname, ssub in _subparsers(sub).items():
                parts.append(f"### `romkit {name} {sname}`\n")
                parts.append("```text\n" + ssub.format_help().rstrip() + "\n```\n")
    finally:
        if old is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = old
    return "\n".join(parts)


def main(out: str | None = None) -> Path | None:
    """Write docs/cli.md of the checkout (or `out`).

    Parameters
    ----------
    out : str, optional
        The file to write. Without it, and outside a checkout (no ``docs/`` beside the
        package), the page is printed to standard output instead.

    Returns
    -------
    Path or None
        The file written, or None when printed.
    """
    from romkit.io.atomic import atomic_write

    docs = Path(__file__).resolve().parents[1] / "docs"
    if out is None and not docs.is_dir():
        sys.stdout.write(cli_markdown())
        return None
    path = Path(out) if out else docs / "cli.md"
    with atomic_write(path, "w", newline="\n") as fh:
        fh.write(cli_markdown())
    return path


if __name__ == "__main__":
    written = main(sys.argv[1] if len(sys.argv) > 1 else None)
    if written is not None:
        print(written)
