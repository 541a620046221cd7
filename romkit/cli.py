"""The `romkit` command line. It parses arguments and calls the library."""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Sequence
from typing import Any, cast

from romkit import __version__
from romkit.cli_args import _add_force_arg, _add_rig_args, positive_int
from romkit.cli_commands import (
    EXIT_DATA_ERROR,
    EXIT_INTERRUPTED,
    EXIT_NO_GRASP,
    EXIT_OK,
    EXIT_USAGE,
    _cmd_examples,
    _cmd_fit,
    _cmd_grasp,
    _cmd_info,
    _cmd_plot_limits,
    _cmd_plot_rom,
    _cmd_plot_take,
    _cmd_score,
    _cmd_synth,
)
from romkit.cli_logging import configure_logging

_log = logging.getLogger("romkit.cli")

__all__ = [
    "EXIT_DATA_ERROR",
    "EXIT_INTERRUPTED",
    "EXIT_NO_GRASP",
    "EXIT_OK",
    "EXIT_USAGE",
    "build_parser",
    "main",
]

_EPILOG = f"""\
exit status:
  {EXIT_OK}    success
  {EXIT_DATA_ERROR}    bad input or data: a file that cannot be read or parsed, a bad value, a
       failed write (the error names the file and what was expected; nothing is written)
  {EXIT_USAGE}    usage error: unknown command or flag, missing argument (argparse)
  {EXIT_NO_GRASP}    romkit grasp: the scene was solved but no candidate grasp is feasible
       (result.json says why; no result.bvh)
  {EXIT_INTERRUPTED}  interrupted (Ctrl-C); 141: output pipe closed (e.g. piped into head)

output: results (reports with their notes, "wrote FILE" lines, or with --json one JSON
document) go to stdout; errors, warnings and log messages to stderr, as "romkit COMMAND:
...". -v adds progress messages (-vv: debugging); -q leaves only errors on stderr (no
warnings or progress bar). Both go after the command (romkit fit -q ...).
"""


def _log_flags() -> argparse.ArgumentParser:
    common = argparse.ArgumentParser(add_help=False)
    g = common.add_argument_group("logging")
    g.add_argument(
        "-v", "--verbose", action="count", default=0, help="more messages on stderr (-vv: debug)"
    )
    g.add_argument(
        "-q",
        "--quiet",
        action="store_true",
        help="only errors on stderr: no warnings or progress bar (stdout unchanged)",
    )
    return common


def _json_flag(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument("--json", action="store_true", help=f"print {what} as JSON on stdout")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every romkit command.

    Returns
    -------
    argparse.ArgumentParser
        The ``romkit`` parser with one subparser per command.
    """
    parser = argparse.ArgumentParser(
        prog="romkit",
        description=(
            "Learn human joint range of motion from motion capture and synthesise natural "
            "arm postures."
        ),
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"romkit {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    _add_parser = sub.add_parser

    def add_parser(name, **kw):
        return _add_parser(name, parents=[_log_flags()], **kw)

    cast(Any, sub).add_parser = add_parser  # every command takes -v/-q

    info = sub.add_parser(
        "info",
        help="describe motion files: joints, frames, unit, height, arm chains",
        description=(
            "Print, for each file, its joints, frames, frame rate, duration, the detected "
            "length unit and standing height in metres, the detected arm chains and any "
            "warnings. BVH files and CMU ASF/AMC takes (give the .amc; its .asf is found "
            "beside it) are read."
        ),
    )
    info.add_argument("files", nargs="+", metavar="FILE", help="BVH or AMC files")
    info.add_argument(
        "--unit",
        default="auto",
        choices=["auto", "m", "cm", "mm", "inch", "cmu"],
        help="length unit of the files (default: detect from the body's size)",
    )
    info.add_argument(
        "--strict", action="store_true", help="treat a frame-count mismatch as an error"
    )
    _add_rig_args(info)
    _json_flag(info, "a list with one object per file")
    info.set_defaults(func=_cmd_info)

    score = sub.add_parser(
        "score",
        help="anatomical arm angles and naturalness costs of every frame of a take",
        description=(
            "Compute, for every frame, the 7 anatomical arm angles (degrees), each "
            "naturalness cost term, the total, and which angles are outside the reference "
            "limits (JARM 1995). Prints the share of frames outside the limits per DOF and "
            "cost percentiles; with -o writes every frame as CSV (an existing file is kept "
            "unless --force)."
        ),
    )
    score.add_argument("take", metavar="TAKE", help="a BVH file, or an AMC file beside its ASF")
    score.add_argument(
        "--side", choices=["left", "right", "both"], default="both", help="which arm (both)"
    )
    score.add_argument("-o", "--output", metavar="CSV", help="write per-frame scores here")
    _add_force_arg(score, "CSV")
    _add_rig_args(score)
    score.add_argument(
        "--preset",
        choices=["marler2009", "seed"],
        default="marler2009",
        help="discomfort form (default marler2009)",
    )
    score.add_argument(
        "--limits", choices=["jarm1995", "aaos1965"], default="jarm1995", help="reference limits"
    )
    score.add_argument(
        "--rom",
        metavar="MODEL.npz",
        help="learnt ROM model for the density term (default: the model shipped with romkit)",
    )
    score.add_argument(
        "--no-density", action="store_true", help="leave out the learnt-density term"
    )
    _json_flag(
        score,
        "the summary (observed min/max per angle, reference limits, cost percentiles; "
        "with --rom the model's learnt limits too)",
    )
    score.set_defaults(func=_cmd_score)

    synth = sub.add_parser(
        "synth",
        help="write a synthetic take whose arm explores a known ROM, with its ground truth",
        description=(
            "Write a BVH take (cm) of a CMU-like body whose arm moves through a known range of "
            "motion (JARM 1995 limits, a shoulder swing cone and a swing-dependent axial "
            "rotation range, Gaussian measurement noise), and OUT.truth.json beside it. "
            "Existing files are kept unless --force."
        ),
    )
    synth.add_argument(
        "output", metavar="OUT.bvh", help="the BVH file to write (an output, not an input take)"
    )
    synth.add_argument(
        "--force", action="store_true", help="replace OUT.bvh and its truth if they exist"
    )
    synth.add_argument("--frames", type=int, default=2400, help="number of frames (2400)")
    synth.add_argument("--fps", type=float, default=120.0, help="frame rate (120)")
    synth.add_argument("--side", choices=["left", "right", "both"], default="right")
    synth.add_argument("--seed", type=int, default=0, help="random seed (0)")
    synth.add_argument(
        "--style",
        choices=["reflect", "sweep", "dwell", "mixed"],
        default="reflect",
        help="exploration style: reflect (uniform up to the limits; default), sweep, dwell, mixed",
    )
    synth.add_argument(
        "--noise", type=float, default=1.0, metavar="DEG", help="measurement noise, degrees (1)"
    )
    synth.add_argument(
        "--skeleton",
        metavar="TAKE",
        help="use this take's body (its calibration pose as frame 0) instead of the CMU-like one",
    )
    _add_rig_args(synth)
    synth.set_defaults(func=_cmd_synth)

    fit = sub.add_parser(
        "fit",
        help="learn the arm's range of motion from takes and save the model",
        description=(
            "Fit a ROM model on motion-capture takes: densities of the shoulder, elbow and "
            "wrist rotations (in anatomical frames, both arms pooled) and the learnt limits of "
            "the 7 arm angles. Inserted T-pose frames are dropped with a note. Prints a report "
            "beside the JARM 1995 reference values and writes the model atomically (an "
            "existing MODEL.npz is kept unless --force; checked before fitting)."
        ),
    )
    fit.add_argument("takes", nargs="+", metavar="TAKE", help="BVH files, or AMC files")
    fit.add_argument("-o", "--output", metavar="MODEL.npz", required=True, help="model file")
    _add_force_arg(fit, "MODEL.npz")
    fit.add_argument("--side", choices=["left", "right", "both"], default="both")
    fit.add_argument(
        "--joints",
        nargs="+",
        metavar="JOINT",
        default=["shoulder", "elbow", "wrist"],
        help=(
            "what to fit: arm roles shoulder, elbow, wrist (anatomical frames, both arms "
            "pooled) and/or skeleton joint names (local rotations); default the three roles"
        ),
    )
    fit.add_argument(
        "--jobs", type=positive_int, default=1, metavar="N", help="worker processes (1)"
    )
    fit.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run the tasks on a dask.distributed cluster (needs the [dask] extra)",
    )
    fit.add_argument(
        "--strict", action="store_true", help="treat a frame-count mismatch as an error"
    )
    fit.add_argument(
        "--skip-bad",
        action="store_true",
        help="go on past files that cannot be read, and list them (default: stop, write nothing)",
    )
    fit.add_argument(
        "--no-limits", action="store_true", help="do not learn the angle limits (faster)"
    )
    fit.add_argument(
        "--no-swivel",
        action="store_true",
        help="do not fit the pose-conditioned swivel density (density: joint)",
    )
    fit.add_argument(
        "--limit-samples",
        type=int,
        default=0,
        metavar="N",
        help="samples per angle for the limit fit (0, the default: all)",
    )
    _add_rig_args(fit)
    _json_flag(fit, "the report (bandwidths per joint, learnt limits per angle)")
    fit.set_defaults(func=_cmd_fit)

    grasp = sub.add_parser(
        "grasp",
        help="the most natural upper-limb posture grasping an object of a scene file",
        description=(
            "Solve the grasp a scene file describes (see docs/scene-format.md): candidate hand "
            "poses around the grasp point, the fingers closed on the object, the swivel angle "
            "of least naturalness cost for each; print every candidate and the winner, and "
            "write result.json and result.bvh (the reach to the grasp, an animation). The "
            "run's files are one set: all written, or none (docs/io.md); an earlier run's "
            "files are kept unless --force, which replaces the set and removes its stale "
            "members."
        ),
    )
    grasp.add_argument("scene", metavar="SCENE.yaml", help="the scene file")
    grasp.add_argument(
        "-o",
        "--output",
        metavar="DIR",
        help="output folder (default: the scene's output.directory)",
    )
    grasp.add_argument("--rom", metavar="MODEL.npz", help="learnt ROM model (overrides the scene)")
    _add_force_arg(grasp, "an earlier run's files")
    grasp.add_argument("--render", metavar="PNG", help="render the winning posture (pyvista)")
    grasp.add_argument(
        "--plot-cost", metavar="PNG", help="plot the winner's cost along the swivel circle"
    )
    grasp.add_argument(
        "--render-candidates",
        action="store_true",
        help="with --render: draw every candidate's wrist frame and elbow too",
    )
    grasp.set_defaults(func=_cmd_grasp)

    plot = sub.add_parser("plot", help="pictures of ROM models and takes (PNG)")
    psub = plot.add_subparsers(dest="what", metavar="WHAT")
    psub.required = True
    _add_plot = psub.add_parser
    cast(Any, psub).add_parser = lambda name, **kw: _add_plot(name, parents=[_log_flags()], **kw)
    prom = psub.add_parser("rom", help="a joint's learnt swing density (or swing-twist volume)")
    prom.add_argument("model", metavar="MODEL.npz")
    prom.add_argument("--joint", default="shoulder", help="joint to show (shoulder)")
    prom.add_argument("--volume", action="store_true", help="the swing-twist volume instead")
    prom.add_argument("-o", "--output", required=True, metavar="PNG")
    _add_force_arg(prom, "PNG")
    prom.set_defaults(func=_cmd_plot_rom)
    plim = psub.add_parser("limits", help="per DOF: data, learnt limits, JARM 1995")
    plim.add_argument("model", metavar="MODEL.npz")
    plim.add_argument(
        "--takes", nargs="+", metavar="TAKE", help="takes to show (default: the model's own)"
    )
    plim.add_argument("-o", "--output", required=True, metavar="PNG")
    _add_force_arg(plim, "PNG")
    plim.set_defaults(func=_cmd_plot_limits)
    ptake = psub.add_parser("take", help="one frame of a take: skeleton and arm")
    ptake.add_argument("take", metavar="TAKE")
    ptake.add_argument(
        "--frame", type=int, default=0, help="frame index (0; negative from the end)"
    )
    ptake.add_argument("--side", choices=["left", "right"], default="right")
    ptake.add_argument("-o", "--output", required=True, metavar="PNG")
    _add_force_arg(ptake, "PNG")
    _add_rig_args(ptake)
    ptake.set_defaults(func=_cmd_plot_take)

    examples = sub.add_parser(
        "examples",
        help="copy the example scenes and sample takes into a folder",
        description=(
            "Copy the example grasp scenes (scenes/*.yaml) and the sample takes they and the "
            "README use (*.bvh with their *.truth.json) into DIR, keeping the layout, so "
            "`romkit grasp DIR/scenes/mug.yaml` runs. Existing files are kept unless --force."
        ),
    )
    examples.add_argument("directory", metavar="DIR", help="folder to copy into (created)")
    examples.add_argument("--force", action="store_true", help="overwrite existing files")
    examples.set_defaults(func=_cmd_examples)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (`EXIT_OK` ...).

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments after the program name; by default ``sys.argv[1:]``.

    Returns
    -------
    int
        `EXIT_OK`, `EXIT_DATA_ERROR`, `EXIT_USAGE`, `EXIT_NO_GRASP`,
        `EXIT_INTERRUPTED`, or 141 when the output pipe was closed.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    configure_logging(args)
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("romkit: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except ModuleNotFoundError as exc:  # pictures without the optional viz extra
        if (exc.name or "").split(".")[0] not in ("pyvista", "vtk", "matplotlib"):
            raise
        _log.error("pictures need %s: pip install 'romkit[viz]'", exc.name)
        return EXIT_DATA_ERROR
    except BrokenPipeError:  # output piped into a program that stopped reading (head)
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


if __name__ == "__main__":
    raise SystemExit(main())
