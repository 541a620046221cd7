"""Arguments several `romkit` commands share, and the check of their output paths.

`romkit.cli` adds these arguments to its subcommands; `romkit.cli_commands` reads them.
"""

from __future__ import annotations

import argparse
import logging

__all__ = ["positive_int"]

_log = logging.getLogger("romkit.cli")


def positive_int(text: str) -> int:
    """An integer >= 1, for argparse's ``type=``: anything else is a usage error (exit 2).

    Parameters
    ----------
    text : str
        The argument as typed.

    Returns
    -------
    int
    """
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {value}")
    return value


def _add_rig_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--rig",
        metavar="FILE",
        help="rig mapping file (YAML: joints per arm role; see docs/rigs.md)",
    )
    p.add_argument(
        "--rest-frame",
        type=int,
        metavar="N",
        help="calibration frame (T/A-pose) for the arm geometry; wins over the rig file's",
    )


def _add_force_arg(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument("--force", action="store_true", help=f"replace {what} if it exists")


def _outputs_free(*paths, force: bool) -> bool:
    """Before any work: are the outputs new paths (or, with --force, regular files)?

    Logs the refusal (an existing file without --force; a link, FIFO, device or
    folder always) and returns False; nothing is written then.
    """
    from romkit.io.atomic import check_output_path

    try:
        for path in paths:
            if path is not None:
                check_output_path(path, overwrite=force)
    except FileExistsError as exc:
        _log.error("%s (--force replaces it)", exc)
        return False
    except OSError as exc:
        _log.error("%s", exc)
        return False
    return True


def _log_write_error(exc: BaseException) -> None:
    _log.error("%s%s", exc, " (--force replaces it)" if isinstance(exc, FileExistsError) else "")


def _rig(args: argparse.Namespace):
    """The rig mapping of --rig / --rest-frame, or None."""
    import dataclasses

    from romkit.skeleton.rigfile import RigMapping, load_rig

    mapping = load_rig(args.rig) if args.rig else None
    if args.rest_frame is not None:
        mapping = dataclasses.replace(mapping or RigMapping(), rest_frame=args.rest_frame)
    return mapping
