"""The `romkit` commands: each takes the parsed arguments and calls the library.

`romkit.cli` builds the parser and runs a command; the library modules each command
needs are imported inside it, so a command imports only what it uses
(tests/test_imports.py).
"""

from __future__ import annotations

import argparse
import gc
import json
import logging
import sys
import warnings

from romkit.cli_args import _log_write_error, _outputs_free, _rig

__all__ = ["EXIT_DATA_ERROR", "EXIT_INTERRUPTED", "EXIT_NO_GRASP", "EXIT_OK", "EXIT_USAGE"]


#: Exit statuses of every command (listed in `romkit --help` and docs/cli.md).
EXIT_OK = 0
EXIT_DATA_ERROR = 1
EXIT_USAGE = 2
EXIT_NO_GRASP = 3
EXIT_INTERRUPTED = 130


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
    from romkit.arm.joint_limits import limits_from_reference
    from romkit.arm.score import (
        format_score_summary,
        score_motion,
        score_summary_dict,
        write_scores_csv,
    )
    from romkit.io.reader import read_motion

    if not _outputs_free(args.output, force=args.force):
        return EXIT_DATA_ERROR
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
            write_scores_csv(scores, args.output, overwrite=args.force)
    except (OSError, ValueError) as exc:
        _log_write_error(exc)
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
        if (args.rig or args.rest_frame is not None) and not args.skeleton:
            raise ValueError("--rig and --rest-frame describe a --skeleton TAKE; give one")
        template = _synth_template(args)
        bvh, truth = write_take(
            args.output, rom, args.frames, args.fps, side=args.side, seed=args.seed,
            exploration=Exploration(style=args.style), overwrite=args.force,
            skeleton=template, rig=_rig(args) if template is not None else None,
        )  # fmt: skip
    except FileExistsError as exc:
        print(f"romkit synth: error: {exc} (--force replaces it)", file=sys.stderr)
        return 1
    except (OSError, ValueError) as exc:
        _log.error("%s", exc)
        return EXIT_DATA_ERROR
    _wrote(args, bvh, truth)
    return EXIT_OK


def _synth_template(args: argparse.Namespace):
    """The take of ``synth --skeleton``, or None."""
    if not args.skeleton:
        return None
    from romkit.io.reader import read_motion

    return read_motion(args.skeleton)


def _cmd_fit(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from romkit.errors import MocapParseError, RomkitWarning
    from romkit.rom.fitting import fit_takes
    from romkit.rom.report import format_model_report

    if not _outputs_free(args.output, force=args.force):
        _log.error("nothing written")
        return EXIT_DATA_ERROR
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
                rig=_rig(args), swivel=not args.no_swivel,
            )  # fmt: skip
        bar.close()
        for b in stages.values():
            b.close()
        if result.model is None:
            raise ValueError("no take could be fitted")
        result.model.save(args.output, overwrite=args.force)
    except (OSError, MocapParseError, ValueError) as exc:
        bar.close()
        _log_write_error(exc)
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
    from romkit.scene.model import load_scene
    from romkit.scene.solve import format_solution, solve_scene, write_results

    try:
        scene = load_scene(args.scene)
        rom = None
        if args.rom:
            from romkit.rom.model import RomModel

            rom = RomModel.load(args.rom)
        # The modules imported so far are never garbage: frozen, the solve's full garbage
        # collections skip their objects (~20 of the command's ~350 ms of CPU, measured);
        # unfrozen after, so an in-process caller's collector is as it was.
        gc.freeze()
        try:
            solution = solve_scene(scene, rom=rom)
        finally:
            gc.unfreeze()
        render = _figure("write_grasp_render", candidates=args.render_candidates)
        pictures = {}
        if args.render:
            pictures["render (--render)"] = (args.render, render)
        if args.plot_cost:
            pictures["cost plot"] = (args.plot_cost, _figure("write_grasp_cost_plot"))
        paths = write_results(
            solution, args.output or scene.output.directory, render=render, pictures=pictures,
            overwrite=args.force,
        )  # fmt: skip
    except (OSError, ValueError) as exc:
        _log_write_error(exc)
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
    if not _outputs_free(args.output, force=args.force):
        return EXIT_DATA_ERROR
    try:
        path = make()
    except (OSError, ValueError, KeyError) as exc:
        _log_write_error(exc)
        return EXIT_DATA_ERROR
    _wrote(args, path)
    return EXIT_OK


def _cmd_plot_rom(args: argparse.Namespace) -> int:
    from romkit.rom.model import RomModel
    from romkit.viz.figures import write_rom_render

    return _plot(
        args,
        lambda: write_rom_render(
            RomModel.load(args.model),
            args.joint,
            args.output,
            volume=args.volume,
            overwrite=args.force,
        ),
    )


def _cmd_plot_limits(args: argparse.Namespace) -> int:
    from romkit.rom.model import RomModel
    from romkit.viz.figures import write_limits_plot

    return _plot(
        args,
        lambda: write_limits_plot(
            RomModel.load(args.model),
            args.output,
            args.takes,
            model_path=args.model,
            overwrite=args.force,
        ),
    )


def _cmd_plot_take(args: argparse.Namespace) -> int:
    from romkit.io.reader import read_motion
    from romkit.viz.figures import write_take_render

    def make():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            motion = read_motion(args.take)
        return write_take_render(
            motion, args.frame, args.output, args.side, rig=_rig(args), overwrite=args.force
        )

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
