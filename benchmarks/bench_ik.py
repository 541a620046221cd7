"""Benchmark: analytic swivel IK + all naturalness cost terms vs a numerical IK.

Run: ``python benchmarks/bench_ik.py [--pairs 1000000] [--chunk 65536] [--numeric 200]``.

Evaluations are (wrist pose, phi) pairs: ``n_pose`` poses times ``n_phi`` swivel angles,
processed in chunks of whole poses to bound memory. The numerical baseline solves the
same targets (wrist position, hand rotation and swivel angle) with
`scipy.optimize.least_squares` on the 7 angles, then evaluates the same costs.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.optimize import least_squares

from romkit.arm import ArmModel, NaturalnessCost, WristPose, solve_ik, swivel_angle_from_positions
from romkit.arm.joint_limits import jarm_1995_limits


class GaussianDensity:
    """Stand-in for the learnt density: independent Gaussians per joint group."""

    def __init__(self) -> None:
        self.mean = np.radians([40.0, 30.0, 10.0, 60.0, 10.0, 0.0, -10.0])
        self.inv_sd = 1.0 / np.radians([40.0, 30.0, 30.0, 40.0, 40.0, 30.0, 15.0])

    def densities(self, v: np.ndarray) -> np.ndarray:
        z = (v - self.mean) * self.inv_sd
        q = z * z
        shoulder = q[..., 0] + q[..., 1] + q[..., 2]
        wrist = q[..., 4] + q[..., 5] + q[..., 6]
        groups = [np.exp(-0.5 * shoulder), np.exp(-0.5 * q[..., 3]), np.exp(-0.5 * wrist)]
        return np.stack(groups, axis=-1)


def make_targets(arm: ArmModel, n_pose: int, seed: int = 0) -> tuple[WristPose, np.ndarray]:
    rng = np.random.default_rng(seed)
    lim = jarm_1995_limits()
    v = rng.uniform(lim.lower, lim.upper, (n_pose, 7))
    v[:, 3] = rng.uniform(0.2, 2.4, n_pose)
    fk = arm.forward(v)
    return WristPose(fk.hand_rotation, fk.wrist), v


def analytic(arm, cost, pose, phi, chunk_poses):
    n_pose = pose.shape[0]
    checksum = 0.0
    t0 = time.perf_counter()
    for s in range(0, n_pose, chunk_poses):
        sub = WristPose(
            pose.rotation[s : s + chunk_poses, None], pose.position[s : s + chunk_poses, None]
        )
        res = solve_ik(arm, sub, phi)
        checksum += float(np.sum(cost.total(res.angles)))
    return time.perf_counter() - t0, checksum


def _residual(v, arm, target_r, target_p, target_phi):
    fk = arm.forward(v)
    phi = swivel_angle_from_positions(arm, fk.elbow, fk.wrist)
    return np.concatenate(
        [
            fk.wrist - target_p,
            0.1 * (fk.hand_rotation - target_r).ravel(),
            0.1 * np.array([np.cos(phi) - np.cos(target_phi), np.sin(phi) - np.sin(target_phi)]),
        ]
    )


def numerical(arm, cost, pose, phi_flat, idx):
    ok = 0
    err = []
    t0 = time.perf_counter()
    for i, p in zip(idx, phi_flat, strict=True):  # the baseline is scalar by nature
        r = least_squares(
            _residual, np.full(7, 0.3), args=(arm, pose.rotation[i], pose.position[i], p),
            xtol=1e-12, ftol=1e-12, gtol=1e-12,
        )  # fmt: skip
        cost.total(r.x)
        fk = arm.forward(r.x)
        e = np.linalg.norm(fk.wrist - pose.position[i])
        err.append(e)
        ok += bool(e < 1e-6 and np.abs(fk.hand_rotation - pose.rotation[i]).max() < 1e-6)
    return time.perf_counter() - t0, ok, float(np.median(err))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--pairs", type=int, default=1_000_000)
    ap.add_argument("--phi", type=int, default=100, help="swivel angles per pose")
    ap.add_argument("--chunk", type=int, default=32768, help="pairs per chunk")
    ap.add_argument("--numeric", type=int, default=200, help="pairs for the numerical IK")
    args = ap.parse_args()

    arm = ArmModel.from_anthropometry(1.75, 70.0, "male", side="right")
    cost = NaturalnessCost(
        arm=arm,
        limits=jarm_1995_limits(),
        weights={"displacement": 1.0, "potential": 1e-3, "discomfort": 1.0, "density": 1e-3},
        density=GaussianDensity(),
    )
    n_pose = max(1, args.pairs // args.phi)
    pose, _ = make_targets(arm, n_pose)
    phi = np.linspace(-np.pi, np.pi, args.phi, endpoint=False)
    chunk_poses = max(1, args.chunk // args.phi)
    analytic(
        arm,
        cost,
        WristPose(pose.rotation[:chunk_poses], pose.position[:chunk_poses]),
        phi,
        chunk_poses,
    )
    t_ik_only = time.perf_counter()
    for s in range(0, n_pose, chunk_poses):
        sub = WristPose(
            pose.rotation[s : s + chunk_poses, None], pose.position[s : s + chunk_poses, None]
        )
        solve_ik(arm, sub, phi)
    t_ik_only = time.perf_counter() - t_ik_only
    t_an, _ = analytic(arm, cost, pose, phi, chunk_poses)
    n_eval = n_pose * args.phi

    rng = np.random.default_rng(1)
    idx = rng.integers(0, n_pose, args.numeric)
    phis = rng.choice(phi, args.numeric)
    t_num, ok, med_err = numerical(arm, cost, pose, phis, idx)

    rate_an = n_eval / t_an
    rate_num = args.numeric / t_num
    rows = [
        ("analytic IK only", n_eval, t_ik_only, n_eval / t_ik_only, ""),
        ("analytic IK + 4 cost terms", n_eval, t_an, rate_an, ""),
        ("numerical IK (least_squares) + costs", args.numeric, t_num, rate_num,
         f"{ok}/{args.numeric} converged, median wrist error {med_err:.1e} m"),
    ]  # fmt: skip
    print(f"{'method':40s} {'evals':>9s} {'seconds':>9s} {'evals/s':>12s}  notes")
    for name, n, t, r, note in rows:
        print(f"{name:40s} {n:9d} {t:9.3f} {r:12.4g}  {note}")
    print(f"speed-up analytic / numerical: {rate_an / rate_num:.3g}x")
    print(f"target >= 1e6 evals/s: {'met' if rate_an >= 1e6 else 'NOT met'}")


if __name__ == "__main__":
    main()
