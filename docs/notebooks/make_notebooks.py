"""Write the example notebooks of docs/notebooks/, without outputs.

The notebooks are generated from the cell sources below so that a change to them is a
reviewable diff of this file. Run from anywhere:

    python docs/notebooks/make_notebooks.py            # rewrite the .ipynb files
    python docs/notebooks/make_notebooks.py --check    # exit 1 if they are out of date

`tests/test_notebooks.py` executes every notebook (and checks they are up to date).
"""

from __future__ import annotations

import argparse
import sys
import textwrap
from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

HERE = Path(__file__).resolve().parent


def md(text: str):
    return new_markdown_cell(textwrap.dedent(text).strip("\n"))


def code(text: str):
    return new_code_cell(textwrap.dedent(text).strip("\n"))


# ---------------------------------------------------------------- shared cells

SETUP = code(
    """
    import os
    import tempfile
    from pathlib import Path

    import matplotlib.pyplot as plt
    import numpy as np
    from IPython.display import Image, display

    from romkit.viz import opengl_available

    # The repository: the first folder at or above the working directory (docs/notebooks)
    # that holds mocap_samples/, the synthetic takes every clone has.
    here = Path.cwd().resolve()
    REPO = next((p for p in (here, *here.parents) if (p / "mocap_samples").is_dir()), None)
    if REPO is None:
        raise FileNotFoundError(f"no mocap_samples/ at or above {here}: run inside romkit's repo")
    SAMPLES = REPO / "mocap_samples"
    # Real captures are not shipped with romkit; they are used when ../shared/mocap (beside
    # the checkout, or $ROMKIT_MOCAP) is there.
    MOCAP = Path(os.environ.get("ROMKIT_MOCAP") or REPO.parent / "shared" / "mocap")
    print("sample takes:", SAMPLES)
    print("real takes:  ", MOCAP if MOCAP.is_dir() else f"none ({MOCAP} not found)")

    # Files written here (models, pictures) go to a scratch folder.
    OUT = Path(tempfile.mkdtemp(prefix="romkit-notebook-"))
    # 3D pictures are rendered off-screen by pyvista, which needs OpenGL.
    GL_OK, GL_WHY = opengl_available()
    if not GL_OK:
        print("no off-screen OpenGL here, the 3D pictures are left out:", GL_WHY)


    def show_png(path):
        # Display a PNG file in the notebook.
        display(Image(filename=str(path)))
    """
)

# ---------------------------------------------------------------- 01_fit_rom

FIT_ROM = [
    md(
        """
        # Fitting a range-of-motion model

        romkit learns an arm's range of motion (ROM) from motion capture: a density over
        the rotations of the shoulder, elbow and wrist (in swing-twist form), and the
        limits of the seven anatomical angles v0..v6 (a noisy-uniform endpoint model
        sampled with emcee). This notebook

        1. loads takes,
        2. fits a model on them (`romkit.rom.fit_takes`),
        3. looks at the shoulder's learnt density,
        4. puts the learnt limits next to the clinical reference values (JARM 1995),
        5. saves the model and reads it back.

        It uses the synthetic takes of `mocap_samples/` (every clone has them), plus two
        real captures from `../shared/mocap` when that folder is there. See
        [`docs/rom.md`](../rom.md) for the method.
        """
    ),
    SETUP,
    md(
        """
        ## 1. The takes

        `romkit.io.read_bvh` reads a BVH file into a `Motion` (lengths in metres, the unit
        detected from the body's height). A synthetic take's `.truth.json` says which arms
        explore their range; the other arm of a one-arm take idles, so it is left out of
        the fit. The real takes use both arms.
        """
    ),
    code(
        """
        from romkit.io import read_bvh
        from romkit.synth import read_truth

        takes = sorted(SAMPLES.glob("synth_arm_*.bvh"))
        sides = [tuple(read_truth(p)[1]["sides"]) for p in takes]
        for rel in ("cmu/01_01.bvh", "optitrack/louise.bvh"):
            if (MOCAP / rel).exists():
                takes.append(MOCAP / rel)
                sides.append(("left", "right"))

        for path, arms in zip(takes, sides, strict=True):
            motion = read_bvh(path)
            print(
                f"{path.name:18s} {motion.n_frames:5d} frames at {motion.frame_rate:5.1f} fps"
                f" ({motion.duration:5.1f} s), {motion.n_joints} joints; arms: {', '.join(arms)}"
            )
        """
    ),
    md(
        """
        ## 2. Fitting

        `fit_takes` reads every take, turns each arm's frames into joint rotations and arm
        angles, fits one density per joint on the pooled data, and learns the angle
        limits. `limit_samples=1000` runs the limit fit on a random 1000 frames per angle,
        which keeps this notebook fast (the 95% intervals come out a little wider than
        with all frames). With short chains emcee may warn that they are shorter than 50
        autocorrelation times; `limit_params={"n_steps": 4000}` runs longer ones.
        """
    ),
    code(
        """
        import time

        from romkit.rom import fit_takes

        t0 = time.perf_counter()
        fit = fit_takes(takes, sides_per_take=sides, limit_samples=1000)
        model = fit.model
        print(model, f"fitted in {time.perf_counter() - t0:.1f} s")
        for take in fit.takes:
            # Frames whose wrist angles (v5, v6) are 0: a wrist the capture never moves.
            still = np.mean(np.all(np.abs(take.angles[:, 5:]) < 1e-9, axis=1))
            name, n = Path(take.path).name, len(take.angles)
            print(f"  {name:18s} {n:6d} arm samples; wrist exactly neutral in {still:.0%}")
        for note in fit.notes:
            print("note:", note)
        """
    ),
    md(
        """
        A take whose capture does not move the wrist (CMU's `01_01`, among the real
        takes, has its wrist angles exactly 0 in almost every frame) piles its frames at
        the neutral wrist: with it in the fit, the learnt wrist density peaks sharply
        there (see the wrist column below and the spikes at 0 in the limits plot). Leave
        such takes out of a wrist model (`fit_takes(..., joints=("shoulder", "elbow"))`
        fits without the wrist).

        ## 3. The shoulder's density

        The picture shows the density of the upper arm's direction (the swing, integrated
        over the twist) on the unit sphere, in the shoulder's side frame, with the 95% and
        99% highest-density regions and the swing directions of the first take as black
        points. It is rendered off-screen to a PNG.
        """
    ),
    code(
        """
        from romkit.rom.features import arm_joint_quaternions
        from romkit.viz import plot_swing_density, save_png, swing_directions

        if GL_OK:
            q = arm_joint_quaternions(read_bvh(takes[0]), "right")["shoulder"]
            plotter = plot_swing_density(
                model, "shoulder", data_directions=swing_directions(q), window_size=(900, 680)
            )
            show_png(save_png(plotter, OUT / "shoulder_swing.png"))
            plotter.close()
        """
    ),
    md(
        """
        The densities of a few postures (per joint; `model.densities(v)` takes the seven
        angles in radians). A posture nobody in the takes reached has a density near 0.
        """
    ),
    code(
        """
        postures = {
            "arm hanging, elbow slightly bent": [0, 0, 0, 10, 0, 0, 0],
            "reaching forward": [80, 10, 0, 40, 0, 0, 0],
            "hand to mouth": [40, 10, 20, 130, 0, 0, 0],
            "arm behind the back, straight": [-80, 0, 0, 0, 0, 0, 0],
        }
        dens = model.densities(np.radians(list(postures.values())))
        print(f"{'posture':34s}" + "".join(f"{j:>12s}" for j in model.joints))
        for name, d in zip(postures, dens, strict=True):
            print(f"{name:34s}" + "".join(f"{x:12.3g}" for x in d))
        """
    ),
    md(
        """
        ## 4. Learnt limits and the reference values

        `plot_limits` shows, per angle, the data's histogram, the learnt limits (solid)
        with their 95% posterior intervals (shaded) and endpoint density, and the JARM
        1995 reference limits (dashed).
        """
    ),
    code(
        """
        from romkit.viz import plot_limits

        angles = np.concatenate([take.angles for take in fit.takes])
        fig, axes = plot_limits(angles, model)
        plt.show()
        """
    ),
    md(
        """
        The same numbers as a table, in degrees. The learnt limits are the range the takes
        explore, so they sit inside the clinical ones wherever the subjects did not reach
        their end range.
        """
    ),
    code(
        """
        from IPython.display import Markdown

        from romkit.rom import jarm_1995_limits

        ref = jarm_1995_limits()
        lim = model.limits
        rows = [
            "| angle | JARM lower | learnt lower (95% interval) "
            "| JARM upper | learnt upper (95% interval) |",
            "|---|---:|---:|---:|---:|",
        ]
        for i, name in enumerate(lim.names):
            lo, hi = np.degrees(lim.lower_interval[i]), np.degrees(lim.upper_interval[i])
            rows.append(
                f"| {name.replace('_', ' ')} | {ref.lower_degrees[i]:.0f}"
                f" | {np.degrees(lim.lower[i]):.1f} ({lo[0]:.1f} to {lo[1]:.1f})"
                f" | {ref.upper_degrees[i]:.0f}"
                f" | {np.degrees(lim.upper[i]):.1f} ({hi[0]:.1f} to {hi[1]:.1f}) |"
            )
        display(Markdown("\\n".join(rows)))
        """
    ),
    md(
        """
        ## 5. Saving and loading

        `model.save` writes a versioned `.npz` (density tables, limits and a JSON header
        with the provenance); `RomModel.load` reads it back. A scene file uses such a
        model with `rom: path/to/model.npz`, and `romkit fit` writes the same format.
        """
    ),
    code(
        """
        from romkit.rom import RomModel

        path = OUT / "my_rom.npz"
        model.save(path)
        loaded = RomModel.load(path)
        print(loaded, f"({path.stat().st_size / 1e6:.1f} MB)")
        print("fitted on:", ", ".join(Path(t["path"]).name for t in loaded.provenance["takes"]))

        v = angles[:: max(1, len(angles) // 500)]
        assert np.allclose(loaded.densities(v), model.densities(v))
        for key in ("lower", "upper", "lower_interval", "upper_interval"):
            assert np.allclose(getattr(loaded.limits, key), getattr(lim, key))
        print("the reloaded model has the same densities and limits")
        """
    ),
]

# ---------------------------------------------------------------- 02_grasp

GRASP = [
    md(
        """
        # Synthesising a grasp posture

        Given an object, a grasp point and a Kamakura grasp type, romkit places the hand
        on the object in a set of candidate wrist poses (the grasp frame turned about its
        axes), solves the arm's inverse kinematics for each along the swivel circle (the
        elbow's free rotation about the shoulder-wrist axis), and keeps the most natural
        posture: the one of least cost (joint displacement, potential energy, discomfort
        near the limits, and the learnt ROM density). This notebook

        1. builds a scene in code,
        2. solves it,
        3. looks at the candidates, the cost along the swivel circle and the posture,
        4. changes the grasp type and compares the postures.

        See [`docs/scene-format.md`](../scene-format.md) for every key of a scene.
        """
    ),
    SETUP,
    md(
        """
        ## 1. A scene, in code

        A scene is plain data: the same keys as a YAML scene file
        (`mocap_samples/scenes/mug.yaml` is this one). Here a 1.70 m subject (an
        anthropometric body: origin on the floor between the feet, Y up, facing +Z, left
        +X) grasps a mug standing on a counter 0.30 m in front, round its body with a
        power grasp (PoS), on the mug's right side (angle 270 deg around its axis).
        `scene_from_dict` checks every key and converts to metres and radians.
        """
    ),
    code(
        """
        from romkit.scene import load_scene, scene_from_dict, solve_scene

        mug = {
            "units": "m",
            "body": {"stature": 1.70, "mass": 65, "sex": "male", "arm": "right"},
            "objects": [
                {
                    "name": "mug",
                    "shape": "cylinder",
                    "position": [-0.20, 1.00, 0.30],
                    "radius": 0.04,
                    "height": 0.10,
                }
            ],
            "grasp": {
                "object": "mug",
                "type": "PoS",
                "point": {"surface": {"height": 0.0, "angle": 270}},
            },
        }
        scene = scene_from_dict(mug, base_dir=OUT)
        point, normal = scene.grasp_point()
        obj = scene.grasp_object
        print("object:", obj.name, obj.shape, {k: float(v) for k, v in obj.params.items()})
        print("grasp point (m):", point.round(3), " outward normal:", normal.round(3))
        print("right shoulder (m):", np.round(scene.body.shoulder("right"), 3))

        from_yaml = load_scene(SAMPLES / "scenes" / "mug.yaml")
        same = from_yaml.objects == scene.objects and from_yaml.grasp == scene.grasp
        print("same object and grasp as mug.yaml:", same)
        """
    ),
    md(
        """
        ## 2. Solving it

        `solve_scene` returns a `SceneSolution`; its `best` is the `GraspResult` of the
        winning arm: every candidate's swivel search (`search`), which candidates are
        feasible and why the others are not, and the winner (`best`, `angles`).
        """
    ),
    code(
        """
        from romkit.dofs import ARM_DOF_NAMES

        solution = solve_scene(scene)
        result = solution.best
        i = result.best
        print(f"success: {result.success}; {result.side} arm, {result.grasp_type} grasp")
        print(
            f"{result.feasible.sum()} of {result.n_candidates} candidates feasible; winner: "
            f"candidate {i}, the grasp frame turned {np.degrees(result.candidate_angle[i]):+.0f}"
            f" deg about {result.candidate_axis[i]}"
        )
        print(f"swivel angle {np.degrees(result.search.phi[i]):.1f} deg, cost {result.cost:.3f}")
        for name, a in zip(ARM_DOF_NAMES, np.degrees(result.angles), strict=True):
            print(f"  {name:28s} {a:7.1f} deg")
        """
    ),
    md(
        """
        ## 3. Candidates, cost curve and posture

        Each candidate's cost terms at its best swivel angle, weighted (their sum is the
        total cost); infeasible candidates are hatched, the winner has a star.
        """
    ),
    code(
        """
        import re
        from collections import Counter

        from romkit.viz import plot_candidate_costs

        labels = [
            f"{axis}{np.degrees(a):+.0f}"
            for axis, a in zip(result.candidate_axis, result.candidate_angle, strict=True)
        ]
        ax = plot_candidate_costs(result.search, labels=labels, weights=scene.cost.weights)
        ax.set_title("mug, PoS: cost of each candidate (axis and angle of the turn)")
        plt.show()

        # Why the others are infeasible (each reason without its numbers):
        kinds = Counter(re.split(r" by | \\(", r)[0] for r in result.reasons if r)
        for reason, n in kinds.most_common():
            print(f"{n:3d} x {reason}")
        """
    ),
    md(
        """
        The winning candidate's cost along the swivel circle: each term (weighted) and the
        total, where the joints are within their limits, with the iterates of the
        golden-section search that found the minimum. It is computed the way
        `romkit.viz.figures.write_grasp_cost_plot` (behind `romkit grasp --plot-cost`)
        does, with the closed-form inverse kinematics `romkit.arm.ik.solve_ik`.
        """
    ),
    code(
        """
        from romkit.arm.ik import WristPose, solve_ik
        from romkit.viz import plot_swivel_cost

        cost, limits = result.extra["cost"], result.extra["limits"]
        phi = np.linspace(-np.pi, np.pi, 721)
        pose = WristPose(result.poses.rotation[i], result.poses.position[i])
        ik = solve_ik(result.arm, pose, phi)
        ok = limits.contains(ik.angles) & ik.reachable
        total = np.where(ok, cost.total(ik.angles), np.nan)
        # The golden-section brackets of this candidate; the one that ended lowest.
        mine = result.search.trace_candidate == i
        trace_phi, trace_cost = result.search.trace_phi[:, mine], result.search.trace_cost[:, mine]
        k = int(np.argmin(trace_cost[-1]))
        fig, ax = plt.subplots(figsize=(8, 4.5), constrained_layout=True)
        plot_swivel_cost(
            phi,
            cost.terms(ik.angles),
            total,
            trace_phi[:, k],
            trace_cost[:, k],
            ax=ax,
            weights=dict(cost.weights),
            title=f"mug, PoS, candidate {i}: cost along the swivel circle",
        )
        plt.show()
        print(f"feasible swivel angles: {ok.mean():.0%} of the circle")
        """
    ),
    md(
        """
        The posture: arm, hand with its fingers closed on the object, the swivel circle,
        and the candidate wrist frames (feasible ones coloured).
        """
    ),
    code(
        """
        from romkit.viz.figures import write_grasp_render

        if GL_OK:
            show_png(write_grasp_render(solution, OUT / "mug.png"))
        """
    ),
    md(
        """
        A scene is data, so variations are a dictionary update away. Moved 0.6 m further
        away the mug is out of reach, and the result says so:
        """
    ),
    code(
        """
        far = {**mug, "objects": [{**mug["objects"][0], "position": [-0.20, 1.00, 0.90]}]}
        far_result = solve_scene(scene_from_dict(far)).best
        print("success:", far_result.success)
        print("reason:", far_result.reason)
        """
    ),
    md(
        """
        ## 4. Another grasp type, another posture

        A ball (3.5 cm radius) on the counter, taken from above: first with a power grasp
        (PoS, the palm on the ball), then with a circular mild-flexion grasp (CMF, the
        finger tips round it). The hand sits differently on the ball, so the wrist pose,
        and with it the whole arm, changes.
        """
    ),
    code(
        """
        def ball_scene(grasp_type):
            ball = {"name": "ball", "shape": "sphere", "position": [-0.12, 0.985, 0.30]}
            data = {
                "units": "m",
                "body": {"stature": 1.70, "mass": 65, "sex": "female", "arm": "right"},
                "objects": [{**ball, "radius": 0.035}],
                "grasp": {"object": "ball", "type": grasp_type, "point": {"surface": {"polar": 0}}},
            }
            return scene_from_dict(data)


        balls = {t: solve_scene(ball_scene(t)) for t in ("PoS", "CMF")}
        print(f"{'':28s}{'PoS':>9s}{'CMF':>9s}{'change':>9s}")
        pos, cmf = (np.degrees(s.best.angles) for s in balls.values())
        for name, a, b in zip(ARM_DOF_NAMES, pos, cmf, strict=True):
            print(f"{name:28s}{a:9.1f}{b:9.1f}{b - a:+9.1f}")
        for t, s in balls.items():
            r = s.best
            phi_deg = np.degrees(r.search.phi[r.best])
            n_ok = r.feasible.sum()
            print(f"{t}: swivel {phi_deg:6.1f} deg, cost {r.cost:.3f}, {n_ok} candidates feasible")
        """
    ),
    code(
        """
        if GL_OK:
            fig, axes = plt.subplots(1, 2, figsize=(12, 4.8), constrained_layout=True)
            for ax, (t, s) in zip(axes, balls.items(), strict=True):
                ax.imshow(plt.imread(write_grasp_render(s, OUT / f"ball_{t}.png")))
                ax.set_title(f"ball from above, {t}")
                ax.set_axis_off()
            plt.show()
        """
    ),
    md(
        """
        The same on a pen lying on the desk (`mocap_samples/scenes/pen.yaml`): a tip pinch
        (Tip, thumb and index) against a tripod grasp (Tpd, thumb, index and middle
        finger).
        """
    ),
    code(
        """
        pen = load_scene(SAMPLES / "scenes" / "pen.yaml").to_dict()
        pens = {}
        for t in ("Tip", "Tpd"):
            pen["grasp"]["type"] = t
            pens[t] = solve_scene(scene_from_dict(pen)).best
        print(f"{'':28s}{'Tip':>9s}{'Tpd':>9s}{'change':>9s}")
        tip, tpd = (np.degrees(r.angles) for r in pens.values())
        for name, a, b in zip(ARM_DOF_NAMES, tip, tpd, strict=True):
            print(f"{name:28s}{a:9.1f}{b:9.1f}{b - a:+9.1f}")
        """
    ),
]

# ---------------------------------------------------------------- 03_score_take

SCORE = [
    md(
        """
        # Scoring a take: a biomechanics analysis

        For every frame of a take romkit computes the arm's seven anatomical angles, the
        naturalness cost terms of the grasp solver, and which angles are outside the
        clinical reference limits (JARM 1995). This notebook looks at

        1. the angles over time,
        2. the share of time each angle is outside the reference limits,
        3. the naturalness over time,
        4. the frames most outside the learnt range of motion (lowest learnt density).

        It analyses the right arm of the synthetic reach `mocap_samples/reach.bvh`, and of
        the real capture `optitrack/louise.bvh` when `../shared/mocap` is there.
        """
    ),
    SETUP,
    code(
        """
        from romkit.dofs import ARM_DOF_NAMES
        from romkit.io import read_bvh
        from romkit.rom import RomModel, jarm_1995_limits

        SIDE = "right"
        paths = {
            "reach (synthetic)": SAMPLES / "reach.bvh",
            "synth_arm_a (synthetic)": SAMPLES / "synth_arm_a.bvh",
        }
        if (MOCAP / "optitrack" / "louise.bvh").exists():
            paths["louise (OptiTrack)"] = MOCAP / "optitrack" / "louise.bvh"
        motions = {name: read_bvh(p) for name, p in paths.items()}
        for name, m in motions.items():
            print(f"{name:24s} {m.n_frames:5d} frames, {m.duration:5.1f} s")
        # The take analysed in detail: the real one when there is one.
        TAKE = list(motions)[-1]
        motion = motions[TAKE]
        reference = jarm_1995_limits()
        rom = RomModel.default()  # romkit's shipped model (fitted on the synthetic takes)
        print("analysing:", TAKE, "-", SIDE, "arm;", rom)
        """
    ),
    md(
        """
        ## 1. Angles over time

        `arm_angles_from_motion` gives v0..v6 in radians for every frame; the dashed lines
        are the reference limits, and red marks the frames outside them.
        """
    ),
    code(
        """
        from romkit.arm.take import arm_angles_from_motion

        deg = np.degrees(arm_angles_from_motion(motion, SIDE))
        t = motion.times
        fig, axes = plt.subplots(7, 1, figsize=(10, 12), sharex=True, constrained_layout=True)
        for k, ax in enumerate(axes):
            lo, hi = reference.lower_degrees[k], reference.upper_degrees[k]
            ax.plot(t, deg[:, k], lw=1)
            out = (deg[:, k] < lo) | (deg[:, k] > hi)
            ax.plot(t[out], deg[out, k], ".", color="C3", ms=2)
            ax.axhline(lo, color="k", ls="--", lw=0.8)
            ax.axhline(hi, color="k", ls="--", lw=0.8)
            ax.set_ylabel("deg")
            ax.set_title(ARM_DOF_NAMES[k].replace("_", " "), fontsize="medium", loc="left")
        axes[-1].set_xlabel("time (s)")
        fig.suptitle(f"{TAKE}, {SIDE} arm: anatomical angles (dashed: JARM 1995 limits)")
        plt.show()
        """
    ),
    md(
        """
        ## 2. Time outside the reference limits

        `score_motion` scores every frame; `TakeScore.share_outside()` is the fraction of
        frames outside the reference limits, per angle (`TakeScore.outside` per frame).
        Clinical limits are measured on a goniometer from anatomical landmarks; a real
        capture's angles also depend on how its segments were calibrated, so a large share
        outside one limit is worth checking against the capture before it is read as the
        subject's range.
        """
    ),
    code(
        """
        from IPython.display import Markdown

        from romkit.arm.score import score_motion

        scores = {name: score_motion(m, SIDE, density=rom) for name, m in motions.items()}
        rows = ["| angle | " + " | ".join(scores) + " |", "|---|" + "---:|" * len(scores)]
        for k, dof in enumerate(ARM_DOF_NAMES):
            cells = " | ".join(f"{100 * s.share_outside()[k]:.1f}%" for s in scores.values())
            rows.append(f"| {dof.replace('_', ' ')} | {cells} |")
        cells = " | ".join(f"{100 * s.outside.any(axis=1).mean():.1f}%" for s in scores.values())
        rows.append(f"| **any angle** | {cells} |")
        display(Markdown("\\n".join(rows)))

        fig, ax = plt.subplots(figsize=(9, 3.5), constrained_layout=True)
        width = 0.8 / len(scores)
        for j, (name, s) in enumerate(scores.items()):
            ax.bar(np.arange(7) + j * width, 100 * s.share_outside(), width, label=name)
        ax.set_xticks(np.arange(7) + 0.4 - width / 2)
        ax.set_xticklabels([n.replace("_", "\\n") for n in ARM_DOF_NAMES], fontsize="small")
        ax.set_ylabel("% of frames outside")
        ax.legend()
        plt.show()
        """
    ),
    md(
        """
        ## 3. Naturalness over time

        The naturalness cost of each frame and its terms (weighted as in the grasp solver,
        `romkit.arm.score.DEFAULT_WEIGHTS`): displacement from the neutral posture,
        potential energy of the arm, discomfort near the joint limits, and the inverse
        learnt density. Lower is more natural.
        """
    ),
    code(
        """
        from romkit.arm.score import DEFAULT_WEIGHTS

        score = scores[TAKE]
        fig, ax = plt.subplots(figsize=(10, 4), constrained_layout=True)
        for name, term in score.terms.items():
            w = DEFAULT_WEIGHTS[name]
            ax.plot(score.times, w * term, lw=1, label=f"{name} (x {w:g})")
        ax.plot(score.times, score.total, color="k", lw=1.5, label="total")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("cost")
        ax.set_title(f"{TAKE}, {SIDE} arm: naturalness cost per frame")
        ax.legend(ncols=3, fontsize="small")
        plt.show()
        p5, p50, p95 = np.percentile(score.total, [5, 50, 95])
        print(f"total cost: median {p50:.2f}, 5-95% {p5:.2f} to {p95:.2f}")
        """
    ),
    md(
        """
        ## 4. The frames most outside the learnt range of motion

        `RomModel.densities(v)` gives each frame's learnt density at the shoulder, elbow
        and wrist. Their product (the sum of their logs) is how typical the whole posture
        is of the takes the model was fitted on; the frames where it is lowest are the
        ones most outside the learnt ROM. The table gives log10 of each joint's density
        (per steradian per radian; the lowest joint names the culprit) and the angles in
        degrees, for the lowest frame of each episode (frames at least 0.5 s apart).
        """
    ),
    code(
        """
        dens = rom.densities(score.angles)  # (n_frames, 3): shoulder, elbow, wrist
        log_dens = np.log10(np.maximum(dens, 1e-300))
        posture = log_dens.sum(axis=1)

        # The 10 lowest frames, at least half a second apart (one per episode).
        worst = []
        for f in np.argsort(posture):
            if all(abs(score.times[f] - score.times[g]) >= 0.5 for g in worst):
                worst.append(int(f))
            if len(worst) == 10:
                break

        short = ["flex", "abd", "int rot", "elbow", "pron", "palmar", "radial"]
        head = ["frame", "time (s)", *(f"log10 p {j}" for j in rom.joints), *short]
        rows = ["| " + " | ".join(head) + " |", "|" + "---:|" * len(head)]
        for f in worst:
            cells = [f"{f}", f"{score.times[f]:.2f}", *(f"{x:.1f}" for x in log_dens[f])]
            cells += [f"{a:.0f}" for a in np.degrees(score.angles[f])]
            rows.append("| " + " | ".join(cells) + " |")
        display(Markdown("\\n".join(rows)))
        median = np.median(log_dens, axis=0)
        typical = ", ".join(f"{j} {x:.1f}" for j, x in zip(rom.joints, median, strict=True))
        print("median log10 densities over the take:", typical)

        fig, ax = plt.subplots(figsize=(10, 3), constrained_layout=True)
        ax.plot(score.times, posture, lw=1)
        ax.plot(score.times[worst], posture[worst], "o", color="C3", label="the frames above")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("sum of log10 densities")
        ax.set_title(f"{TAKE}, {SIDE} arm: how typical each posture is of the learnt ROM")
        ax.legend()
        plt.show()
        """
    ),
    md(
        """
        The most atypical frame, drawn from the take (skeleton and the analysed arm):
        """
    ),
    code(
        """
        from romkit.viz.figures import write_take_render

        if GL_OK:
            f = worst[0]
            print(f"frame {f} ({score.times[f]:.2f} s)")
            show_png(write_take_render(motion, f, OUT / "worst_frame.png", side=SIDE))
        """
    ),
]

NOTEBOOKS = {
    "01_fit_rom.ipynb": FIT_ROM,
    "02_grasp.ipynb": GRASP,
    "03_score_take.ipynb": SCORE,
}


def build(name: str, cells) -> nbformat.NotebookNode:
    """The notebook `name`, with deterministic cell ids and no outputs."""
    nb = new_notebook(
        metadata={
            "kernelspec": {"display_name": "Python 3", "language": "python", "name": "python3"},
            "language_info": {"name": "python"},
        }
    )
    stem = name.split("_")[0]
    for i, cell in enumerate(cells):
        cell = nbformat.from_dict(dict(cell))
        cell["id"] = f"nb{stem}-{i:02d}"
        nb.cells.append(cell)
    nbformat.validate(nb)
    return nb


def text(nb: nbformat.NotebookNode) -> str:
    out = nbformat.writes(nb)
    return out if out.endswith("\n") else out + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only check they are up to date")
    args = parser.parse_args(argv)
    stale = []
    for name, cells in NOTEBOOKS.items():
        path = HERE / name
        new = text(build(name, cells))
        if args.check:
            if not path.exists() or path.read_text(encoding="utf-8") != new:
                stale.append(name)
        else:
            path.write_text(new, encoding="utf-8")
            print(path)
    if stale:
        print(f"out of date: {', '.join(stale)}; run python {Path(__file__).name}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
