"""The text regression corpus: malformed BVH, ASF, AMC and scene files, and unfittable takes.

Each case derives from a small valid base (``base/``) and names the fragment its error
message must hold. Run from the repository root to (re)write the files::

    python tests/corpus/make_corpus.py

`CASES` maps ``"<kind>/<name>.<ext>"`` to that fragment; ``tests/test_corpus.py`` reads
every file and checks the error. The binary ROM model cases are in ``make_models.py``.
"""

from __future__ import annotations

import re
from pathlib import Path

HERE = Path(__file__).resolve().parent
BASE = HERE / "base"


def _bvh_cases(b: str) -> dict[str, tuple[str, str]]:
    lines = b.split("\n")
    ft = next(i for i, ln in enumerate(lines) if ln.startswith("Frame Time"))

    def row(k: int, col: int, value: str) -> str:
        out = list(lines)
        toks = out[ft + 1 + k].split()
        toks[col] = value
        out[ft + 1 + k] = " ".join(toks)
        return "\n".join(out)

    off = re.compile(r"OFFSET \S+")
    deep = "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n"
    deep += "".join(f"JOINT j{i}\n{{\nOFFSET 0 1 0\nCHANNELS 1 Xrotation\n" for i in range(1100))
    deep += "}\n" * 1101 + "MOTION\nFrames: 0\nFrame Time: 0.01\n"
    return {
        "offset_1e308": (off.sub("OFFSET 1e308", b, count=2), "OFFSET: expected magnitudes"),
        "offset_1e7": (off.sub("OFFSET 1e7", b, count=1), "OFFSET: expected magnitudes"),
        "offset_inf": (off.sub("OFFSET inf", b, count=1), "OFFSET: expected finite"),
        "offset_nan": (off.sub("OFFSET nan", b, count=1), "OFFSET: expected finite"),
        "frame_time_zero": (b.replace(lines[ft], "Frame Time: 0"), "Frame Time: expected"),
        "frame_time_negative": (b.replace(lines[ft], "Frame Time: -0.01"), "Frame Time"),
        "frame_time_day": (b.replace(lines[ft], "Frame Time: 86400"), "seconds per frame"),
        "frame_time_tiny": (b.replace(lines[ft], "Frame Time: 1e-9"), "seconds per frame"),
        "frame_time_nan": (b.replace(lines[ft], "Frame Time: nan"), "Frame Time"),
        "angle_1e6": (row(1, 4, "1000000"), "expected a magnitude <= 36000"),
        "angle_1e300": (row(0, 7, "1e300"), "expected a magnitude <= 36000"),
        "translation_1e300": (row(2, 0, "1e300"), "expected a magnitude <= 1e+06"),
        "value_nan": (row(0, 3, "nan"), "expected finite values"),
        "value_inf": (row(0, 3, "-inf"), "expected finite values"),
        "value_word": (row(0, 3, "nine"), "expected a number"),
        "row_short": (row(1, 0, "").replace("\n ", "\n"), "values in this motion row"),
        "no_motion": (b[: b.index("MOTION")], "MOTION"),
        "unbalanced": (b.replace("}", "", 1), "expected '}'"),
        "empty": ("", "HIERARCHY"),
        "deep_hierarchy": (deep, None),  # valid: reads without recursion
    }


def _asf_cases(a: str) -> dict[str, tuple[str, str]]:
    length = re.compile(r"(\n\s+)length 0\.5")
    return {
        "length_1e308": (length.sub(r"\1length 1e308", a), "length: expected a magnitude"),
        "length_1e7": (length.sub(r"\1length 1e7", a), "length: expected a magnitude"),
        "length_inf": (length.sub(r"\1length inf", a), "length: expected a finite"),
        "length_negative": (length.sub(r"\1length -1", a), "length: expected a non-negative"),
        "units_length_1e308": (a.replace("  length 1.0", "  length 1e308"), "units length"),
        "units_length_zero": (a.replace("  length 1.0", "  length 0"), "units length"),
        "position_1e300": (a.replace("position 0.1 0.2 0.3", "position 1e300 0 0"), "position"),
        "direction_nan": (a.replace("direction 0 1 0", "direction nan 1 0"), "direction"),
        "axis_1e9": (a.replace("axis 0 0 30 XYZ", "axis 0 0 1e9 XYZ"), "axis"),
        "no_end": (a.replace("  end\n  begin\n     id 2", "  begin\n     id 2", 1), "line"),
        "unknown_parent": (a.replace("upper lower side", "uper lower side"), "hierarchy"),
    }


def _amc_cases(m: str) -> dict[str, tuple[str, str]]:
    return {
        "angle_1e6": (m.replace("upper 5 -10 15", "upper 1000000 -10 15"), "magnitude <= 36000"),
        "radians_1e4": (
            m.replace(":DEGREES", ":RADIANS").replace("upper 5 -10 15", "upper 10000 0 0"),
            "(radians): expected a magnitude",
        ),
        "root_1e300": (m.replace("root 0.5 1.0", "root 1e300 1.0"), "tx: expected a magnitude"),
        "value_nan": (m.replace("lower 40 -20", "lower nan -20"), "expected a finite number"),
        "value_word": (m.replace("side 33 -12", "side 33 twelve"), "expected a number"),
        "missing_bone": (m.replace("side -5 60\n", ""), "expected a line for every bone"),
        "too_many_values": (m.replace("lower 40 -20", "lower 40 -20 7"), "lower"),
    }


def _scene_cases(s: str) -> dict[str, tuple[str, str]]:
    deep = "[" * 5000 + "]" * 5000
    block = "".join(" " * i + "- \n" for i in range(1, 60))
    return {
        "deep_flow": (s + f"extra: {deep}\n", "nested deeper than 32 levels"),
        "deep_block": (s + "extra:\n" + block, "nested deeper than 32 levels"),
        "int_10e400": (s.replace("stature: 1.70", "stature: 1" + "0" * 400), "body.stature"),
        "stature_1e300": (s.replace("stature: 1.70", "stature: 1.0e+300"), "body.stature"),
        "position_1e300": (s.replace("[-0.20, 1.00", "[1.0e+300, 1.00"), "objects[0].position"),
        "euler_1e300": (
            s.replace(
                "radius: 0.04", "radius: 0.04\n    orientation: {euler: [1.0e+300], sequence: X}"
            ),
            "objects[0].orientation.euler",
        ),
        "duplicate_top": (s + "units: cm\n", "units: key given twice"),
        "duplicate_nested": (s.replace("  mass: 65", "  mass: 65\n  mass: 80"), "body.mass"),
        "duplicate_flow": (
            s.replace("{method: robust,", "{method: robust, method: golden,"),
            "solver.method: key given twice",
        ),
        "step_0.001": (s.replace("step: 15", "step: 0.001"), "candidates.step"),
        "step_tiny": (s.replace("step: 15", "step: 1.0e-300"), "candidates.step"),
        "scan_huge": (s.replace("scan: 72", "scan: 100000000000"), "solver.scan"),
        "scan_10e400": (s.replace("scan: 72", "scan: 1" + "0" * 400), "solver.scan"),
        "scan_2": (s.replace("scan: 72", "scan: 2"), "solver.scan"),
        "basins_huge": (s.replace("basins: 3", "basins: 1000000"), "solver.basins"),
        "tolerance_tiny": (s.replace("tolerance: 1.0e-6", "tolerance: 1.0e-300"), "tolerance"),
        "iterations_huge": (
            s.replace("tolerance: 1.0e-6", "tolerance: 1.0e-6, max_iterations: 100000000"),
            "solver.max_iterations",
        ),
        "recursive_alias": ("a: &a [1, *a]\n", "alias *a"),
        "python_tag": (s + "x: !!python/object/apply:os.system [echo]\n", "not valid YAML"),
        "list": ("- 1\n- 2\n", "expected a mapping"),
        "bad_yaml": (s + "  : : [\n", "not valid YAML"),
    }


def cases() -> dict[str, tuple[str | bytes, str | None]]:
    """``"<kind>/<name>.<ext>"`` to (file contents, fragment of the expected error).

    A fragment of None marks a valid file that stresses the reader (it must load).
    """
    bvh = (BASE / "base.bvh").read_text()
    asf = (BASE / "base.asf").read_text()
    amc = (BASE / "base.amc").read_text()
    scene = (BASE / "base.yaml").read_text()
    out: dict[str, tuple[str | bytes, str]] = {}
    for kind, ext, made in (
        ("bvh", "bvh", _bvh_cases(bvh)),
        ("asf", "asf", _asf_cases(asf)),
        ("amc", "amc", _amc_cases(amc)),
        ("scene", "yaml", _scene_cases(scene)),
    ):
        for name, (text, fragment) in made.items():
            out[f"{kind}/{name}.{ext}"] = (text, fragment)
    out["scene/not_utf8.yaml"] = (b"units: m\nbody: \xff\xfe\n", "UTF-8")
    return out


#: Takes that read but are too short or too static to fit: name to the error fragment.
FIT_CASES = {
    "one_frame": "too short to fit",
    "two_frames": "too short to fit",
    "static": "too static to fit",
}


def fit_takes_text() -> dict[str, str]:
    """The unfittable takes, from the base BVH (one frame, two frames, 40 equal frames)."""
    b = (BASE / "base.bvh").read_text()
    head, rows = b.split("Frame Time:")
    ft, *values = rows.strip("\n").split("\n")
    head += "Frame Time:" + ft + "\n"

    def take(rows: list[str]) -> str:
        return head.replace(re.search(r"Frames: \d+", head)[0], f"Frames: {len(rows)}") + (
            "\n".join(rows) + "\n"
        )

    return {
        "one_frame": take(values[:1]),
        "two_frames": take(values[:2]),
        "static": take(values[:1] * 40),
    }


def main() -> None:
    for rel, (text, _) in cases().items():
        p = HERE / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(text, bytes):
            p.write_bytes(text)
        else:
            p.write_text(text)
    for name, text in fit_takes_text().items():
        p = HERE / "fit" / f"{name}.bvh"
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)


if __name__ == "__main__":
    main()
