"""Run every benchmark and write their tables into docs/benchmarks.md.

    python benchmarks/write_docs.py [--io-python ../bench-venv/bin/python] [--quick]

Each benchmark runs as its own process; its printed table is copied verbatim into the
page (atomically), with the command, the date and the machine, so the page always holds
the scripts' latest output. `bench_io.py` needs the peer readers (pybvh, bvhio, bvh):
give an interpreter that has them with ``--io-python`` (see benchmarks/README.md).
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent

BENCHMARKS = [
    ("BVH loading and forward kinematics", "bench_io.py", []),
    ("Analytic IK and cost evaluations", "bench_ik.py", []),
    ("ROM density tables and evaluation", "bench_rom.py", []),
    ("romkit fit, whole command", "bench_fit.py", []),
    ("Grasp solver", "bench_grasp.py", ["--scenes", "200", "--baseline-scenes", "30"]),
]


def run(python: str, script: str, args: list[str]) -> tuple[str, float]:
    start = datetime.datetime.now()
    out = subprocess.run(
        [python, str(HERE / script), *args], cwd=REPO, capture_output=True, text=True,
        check=False,
    )  # fmt: skip
    text = out.stdout.rstrip()
    if out.returncode:
        text += f"\n\n[exit status {out.returncode}]\n" + out.stderr[-2000:]
    return text, (datetime.datetime.now() - start).total_seconds()


def main(argv: list[str] | None = None) -> Path:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--io-python", default=sys.executable, help="interpreter for bench_io.py")
    ap.add_argument("--out", type=Path, default=REPO / "docs" / "benchmarks.md")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(REPO))
    from romkit.io.atomic import atomic_write

    lines = [
        "# Benchmarks\n",
        "Written by `python benchmarks/write_docs.py`, which runs every script in `benchmarks/`",
        "and copies what it prints. Figures are ratios measured within one run; times vary from",
        "run to run on a shared machine. How each is measured: "
        "[benchmarks/README.md](../benchmarks/README.md); the swivel-angle validation is in "
        "[validation.md](validation.md).\n",
        f"Run on {datetime.date.today().isoformat()}, {platform.machine()}, "
        f"{os.cpu_count()} cores, Python {platform.python_version()}.\n",
    ]
    for title, script, extra in BENCHMARKS:
        python = args.io_python if script == "bench_io.py" else sys.executable
        text, secs = run(python, script, extra)
        lines.append(f"## {title}\n")
        lines.append(f"`python benchmarks/{script} {' '.join(extra)}`".replace(" `", "`"))
        lines.append(f"({secs:.0f} s)\n")
        lines.append("```text\n" + text + "\n```\n")
    with atomic_write(args.out, "w", newline="\n") as fh:
        fh.write("\n".join(lines))
    return args.out


if __name__ == "__main__":
    print(main())
