"""The `romkit` command line. It parses arguments and calls the library."""

from __future__ import annotations

import argparse
import json
import logging
import sys
import warnings
from collections.abc import Sequence
from typing import Any, cast

from romkit import __version__

__all__ = [
    "EXIT_DATA_ERROR",
    "EXIT_INTERRUPTED",
    "EXIT_NO_GRASP",
    "EXIT_OK",
    "EXIT_USAGE",
    "build_parser",
    "main",
]

#: Exit statuses of every command (listed in `romkit --help` and docs/cli.md).
EXIT_OK = 0
EXIT_DATA_ERROR = 1
EXIT_USAGE = 2
EXIT_NO_GRASP = 3
EXIT_INTERRUPTED = 130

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


def _positive_int(text: str) -> int:
    """An argparse type: an integer >= 1 (else a usage error, exit status 2)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {value}")
    return value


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
            "cost percentiles; with -o writes every frame as CSV."
        ),
    )
    score.add_argument("take", metavar="TAKE", help="a BVH file, or an AMC file beside its ASF")
    score.add_argument(
        "--side", choices=["left", "right", "both"], default="both", help="which arm (both)"
    )
    score.add_argument("-o", "--output", metavar="CSV", help="write per-frame scores here")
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
    synth.set_defaults(func=_cmd_synth)

    fit = sub.add_parser(
        "fit",
        help="learn the arm's range of motion from takes and save the model",
        description=(
            "Fit a ROM model on motion-capture takes: densities of the shoulder, elbow and "
            "wrist rotations (in anatomical frames, both arms pooled) and the learnt limits of "
            "the 7 arm angles. Inserted T-pose frames are dropped with a note. Prints a report "
            "beside the JARM 1995 reference values and writes the model atomically."
        ),
    )
    fit.add_argument("takes", nargs="+", metavar="TAKE", help="BVH files, or AMC files")
    fit.add_argument("-o", "--output", metavar="MODEL.npz", required=True, help="model file")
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
        "--jobs", type=_positive_int, default=1, metavar="N", help="worker processes (1)"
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
            "run's files are one set: all written, with a previous run's ones removed, or "
            "none (docs/io.md)."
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
    prom.set_defaults(func=_cmd_plot_rom)
    plim = psub.add_parser("limits", help="per DOF: data, learnt limits, JARM 1995")
    plim.add_argument("model", metavar="MODEL.npz")
    plim.add_argument(
        "--takes", nargs="+", metavar="TAKE", help="takes to show (default: the model's own)"
    )
    plim.add_argument("-o", "--output", required=True, metavar="PNG")
    plim.set_defaults(func=_cmd_plot_limits)
    ptake = psub.add_parser("take", help="one frame of a take: skeleton and arm")
    ptake.add_argument("take", metavar="TAKE")
    ptake.add_argument(
        "--frame", type=int, default=0, help="frame index (0; negative from the end)"
    )
    ptake.add_argument("--side", choices=["left", "right"], default="right")
    ptake.add_argument("-o", "--output", required=True, metavar="PNG")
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


def _rig(args: argparse.Namespace):
    """The rig mapping of --rig / --rest-frame, or None."""
    import dataclasses

    from romkit.skeleton.rigfile import RigMapping, load_rig

    mapping = load_rig(args.rig) if args.rig else None
    if args.rest_frame is not None:
        mapping = dataclasses.replace(mapping or RigMapping(), rest_frame=args.rest_frame)
    return mapping


def _cmd_info(args: argparse.Namespace) -> int:
    from romkit.io.reader import read_motion
    from romkit.skeleton.summary import format_summary, summarize_motion, summary_dict

    status, rows = EXIT_OK, []
    try:
        rig = _rig(args)
    except (OSError, ValueError) as exc:
        _log.error("%s", exc)
        return EXIT_DATA_ERROR
    for i, path in enumerate(args.files):
        if i and not args.json:
            print()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # kept on the motion and printed below
                motion = read_motion(path, strict=args.strict, unit=args.unit)
        except (OSError, ValueError) as exc:
            _log.error("%s", exc)
            rows.append({"source": str(path), "error": str(exc)})
            status = EXIT_DATA_ERROR
            continue
        try:
            summary = summarize_motion(motion, rig=rig)
        except ValueError as exc:
            _log.error("%s: %s", path, exc)
            rows.append({"source": str(path), "error": str(exc)})
            status = EXIT_DATA_ERROR
            continue
        if args.json:
            rows.append(summary_dict(summary, motion.skeleton.names))
        else:
            print(format_summary(summary, motion.skeleton.names))
    if args.json:
        _print_json(rows)
    return status


def _cmd_score(args: argparse.Namespace) -> int:
    from romkit.arm.score import (
        format_score_summary,
        score_motion,
        score_summary_dict,
        write_scores_csv,
    )
    from romkit.io.reader import read_motion
    from romkit.rom.reference import limits_from_reference

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            motion = read_motion(args.take)
        sides = ["left", "right"] if args.side == "both" else [args.side]
        rig = _rig(args)
        limits = limits_from_reference(args.limits)
        density = model = None
        if args.rom or not args.no_density:
            from romkit.rom.model import RomModel

            model = RomModel.load(args.rom) if args.rom else RomModel.default()
            density = None if args.no_density else model
        scores = [
            score_motion(motion, s, limits=limits, preset=args.preset, density=density, rig=rig)
            for s in sides
        ]
        if args.output:
            write_scores_csv(scores, args.output)
    except (OSError, ValueError) as exc:
        _log.error("%s", exc)
        return EXIT_DATA_ERROR
    if args.json:
        learnt = model.limits if args.rom and model is not None else None
        _print_json(score_summary_dict(scores, args.take, learnt=learnt))
    else:
        print(format_score_summary(scores, args.take))
    if args.output:
        _wrote(args, args.output)
    return EXIT_OK


def _cmd_synth(args: argparse.Namespace) -> int:
    import dataclasses
    import math

    from romkit.synth import Exploration, SyntheticROM, write_take

    try:
        if args.frames < 2:
            raise ValueError(f"--frames: expected at least 2, got {args.frames}")
        if not (args.fps > 0 and math.isfinite(args.fps)):
            raise ValueError(f"--fps: expected a positive number, got {args.fps}")
        if not (args.noise >= 0 and math.isfinite(args.noise)):
            raise ValueError(f"--noise: expected a non-negative number, got {args.noise}")
        rom = dataclasses.replace(SyntheticROM(), sigma=math.radians(args.noise))
        bvh, truth = write_take(
            args.output, rom, args.frames, args.fps, side=args.side, seed=args.seed,
            exploration=Exploration(style=args.style), overwrite=args.force,
        )  # fmt: skip
    except FileExistsError as exc:
        print(f"romkit synth: error: {exc} (--force replaces it)", file=sys.stderr)
        return 1
    except (OSError, ValueError) as exc:
        _log.error("%s", exc)
        return EXIT_DATA_ERROR
    _wrote(args, bvh, truth)
    return EXIT_OK


def _cmd_fit(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from romkit.errors import MocapParseError, RomkitWarning
    from romkit.rom.fitting import fit_takes
    from romkit.rom.report import format_model_report

    sides = ("left", "right") if args.side == "both" else (args.side,)
    bar = tqdm(total=len(args.takes), unit="take", disable=args.quiet, file=sys.stderr)
    frames = 0

    def progress(ts, n):
        nonlocal frames
        if ts is not None:
            frames += sum(ts.source.get("used", {}).values())
        bar.set_postfix(frames=frames)
        bar.update(n)

    stages: dict = {}

    def stage_progress(name, done, total):
        if name not in stages:  # a new stage: the earlier bars are done
            for b in (bar, *stages.values()):
                b.close()
            stages[name] = tqdm(total=total, desc=name, disable=args.quiet, file=sys.stderr)
        stages[name].update(done - stages[name].n)

    caught: list = []
    client = None
    try:
        executor = None
        if args.scheduler:
            from romkit.rom.fitting import dask_executor

            client, executor = dask_executor(args.scheduler)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", RomkitWarning)
            result = fit_takes(
                args.takes, sides=sides, strict=args.strict, skip_bad=args.skip_bad,
                jobs=args.jobs, executor=executor, limits=not args.no_limits,
                limit_samples=args.limit_samples or None,
                joints=tuple(args.joints), progress=progress, stage_progress=stage_progress,
                rig=_rig(args),
            )  # fmt: skip
        bar.close()
        for b in stages.values():
            b.close()
        if result.model is None:
            raise ValueError("no take could be fitted")
        result.model.save(args.output)
    except (OSError, MocapParseError, ValueError) as exc:
        bar.close()
        _log.error("%s", exc)
        _log.error("nothing written")
        return EXIT_DATA_ERROR
    finally:
        if client is not None:
            client.close()
    notes = [*result.notes, *(str(w.message) for w in caught)]
    if args.json:
        from romkit.rom.report import model_report_dict

        _print_json(model_report_dict(result.model) | {"notes": notes})
    else:
        for note in notes:
            print(f"note: {note}")
        for path, err in result.skipped:
            print(f"skipped: {path}: {err}")
        print(format_model_report(result.model))
    _wrote(args, args.output)
    return EXIT_OK


def _cmd_grasp(args: argparse.Namespace) -> int:
    from romkit.grasp.scene import load_scene
    from romkit.grasp.scene_solve import format_solution, solve_scene, write_results

    try:
        scene = load_scene(args.scene)
        rom = None
        if args.rom:
            from romkit.rom.model import RomModel

            rom = RomModel.load(args.rom)
        solution = solve_scene(scene, rom=rom)
        render = _figure("write_grasp_render", candidates=args.render_candidates)
        pictures = {}
        if args.render:
            pictures["render (--render)"] = (args.render, render)
        if args.plot_cost:
            pictures["cost plot"] = (args.plot_cost, _figure("write_grasp_cost_plot"))
        paths = write_results(
            solution, args.output or scene.output.directory, render=render, pictures=pictures,
        )  # fmt: skip
    except (OSError, ValueError) as exc:
        _log.error("%s", exc)
        return EXIT_DATA_ERROR
    print(format_solution(solution))
    _wrote(args, *paths.values())
    return EXIT_OK if solution.success else EXIT_NO_GRASP


def _figure(name: str, **kwargs):
    """A picture writer of `romkit.viz.figures`, imported when first drawn."""

    def draw(solution, path):
        from romkit.viz import figures

        return getattr(figures, name)(solution, path, **kwargs)

    return draw


def _plot(args: argparse.Namespace, make) -> int:
    try:
        path = make()
    except (OSError, ValueError, KeyError) as exc:
        _log.error("%s", exc)
        return EXIT_DATA_ERROR
    _wrote(args, path)
    return EXIT_OK


def _cmd_plot_rom(args: argparse.Namespace) -> int:
    from romkit.rom.model import RomModel
    from romkit.viz.figures import write_rom_render

    return _plot(
        args,
        lambda: write_rom_render(
            RomModel.load(args.model), args.joint, args.output, volume=args.volume
        ),
    )


def _cmd_plot_limits(args: argparse.Namespace) -> int:
    from romkit.rom.model import RomModel
    from romkit.viz.figures import write_limits_plot

    return _plot(
        args,
        lambda: write_limits_plot(
            RomModel.load(args.model), args.output, args.takes, model_path=args.model
        ),
    )


def _cmd_plot_take(args: argparse.Namespace) -> int:
    from romkit.io.reader import read_motion
    from romkit.viz.figures import write_take_render

    def make():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            motion = read_motion(args.take)
        return write_take_render(motion, args.frame, args.output, args.side, rig=_rig(args))

    return _plot(args, make)


def _cmd_examples(args: argparse.Namespace) -> int:
    from pathlib import Path

    from romkit.examples import copy_examples

    try:
        written, kept = copy_examples(args.directory, force=args.force)
    except OSError as exc:
        _log.error("%s", exc)
        return EXIT_DATA_ERROR
    for path in written:
        print(f"wrote {path}")
    for path in kept:
        print(f"kept {path} (exists; --force to overwrite)")
    scene = Path(args.directory) / "scenes" / "mug.yaml"
    print(f"next: romkit grasp {scene}")
    return EXIT_OK


_log = logging.getLogger("romkit.cli")


def _print_json(data) -> None:
    print(json.dumps(data, indent=2, allow_nan=False))


def _wrote(args: argparse.Namespace, *paths) -> None:
    """Report written files on stdout (with --json: on stderr, at -v)."""
    for path in paths:
        if getattr(args, "json", False):
            _log.info("wrote %s", path)
        else:
            print(f"wrote {path}")


class _Formatter(logging.Formatter):
    """``romkit COMMAND: [error: ]message``."""

    def __init__(self, command: str) -> None:
        super().__init__()
        self.command = command

    def format(self, record: logging.LogRecord) -> str:
        kind = "error: " if record.levelno >= logging.ERROR else ""
        return f"romkit {self.command}: {kind}{record.getMessage()}"


def _configure_logging(args: argparse.Namespace) -> None:
    """Messages of every romkit logger to stderr, prefixed with the command."""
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
    _configure_logging(args)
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
