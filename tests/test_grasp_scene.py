"""Scene files: examples load, units convert, validation names key paths, round trip."""

from __future__ import annotations

import copy
import importlib.util
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.spatial.transform import Rotation

from romkit.arm.score import DEFAULT_WEIGHTS
from romkit.errors import RomkitWarning
from romkit.scene.model import (
    SceneError,
    SceneUnitWarning,
    anthropometric_shoulder,
    load_scene,
    scene_from_dict,
)

REPO = Path(__file__).resolve().parents[1]
SCENES = REPO / "mocap_samples" / "scenes"
EXAMPLES = sorted(p.name for p in SCENES.glob("*.yaml"))
HAVE_PRIMITIVES = importlib.util.find_spec("romkit.grasp.primitives") is not None
needs_primitives = pytest.mark.skipif(
    not HAVE_PRIMITIVES, reason="romkit.grasp.primitives is not written yet"
)


def base() -> dict:
    """A valid scene (metres) to break one key at a time."""
    return {
        "units": "m",
        "body": {"stature": 1.70, "mass": 65, "sex": "male"},
        "objects": [
            {"name": "mug", "shape": "cylinder", "position": [-0.2, 1.0, 0.3], "radius": 0.04,
             "height": 0.1},
            {"name": "ball", "shape": "sphere", "position": [0.0, 1.0, 0.3], "radius": 0.035},
        ],
        "grasp": {"object": "mug", "type": "PoS", "point": {"surface": {"angle": 180}}},
    }  # fmt: skip


def errors(data: dict, **kw) -> SceneError:
    with pytest.raises(SceneError) as info:
        scene_from_dict(data, source="scene.yaml", **kw)
    return info.value


def keys(err: SceneError) -> list[str]:
    return [k for k, _ in err.problems]


# ------------------------------------------------------------------ examples
def test_there_are_the_example_scenes():
    for name in ("mug", "ball", "box_edge", "pen", "out_of_reach", "glass_skeleton"):
        assert f"{name}.yaml" in EXAMPLES


@pytest.mark.parametrize("name", EXAMPLES)
def test_every_example_loads_without_warnings(name):
    scene = load_scene(SCENES / name)  # pytest turns RomkitWarning into errors
    assert scene.path == (SCENES / name).resolve()
    assert scene.grasp_object.name == scene.grasp.object
    point = scene.grasp.point
    p = scene.grasp_object.surface_point(point.coords)[0] if point.kind == "surface" else point.near
    assert 0.75 < p[1] < 1.2  # at table height


def test_example_contents():
    mug = load_scene(SCENES / "mug.yaml")
    assert mug.body.kind == "anthropometric" and mug.body.stature == 1.70
    assert mug.arm_side == "right" and mug.rom is None
    assert mug.grasp.type == "PoS" and mug.grasp_object.shape == "cylinder"
    ball = load_scene(SCENES / "ball.yaml")
    assert ball.units == "cm" and ball.arm_side == "both"
    np.testing.assert_allclose(ball.grasp_object.position, [-0.12, 0.985, 0.30])
    assert ball.grasp_object.params["radius"] == pytest.approx(0.035)
    np.testing.assert_allclose(ball.grasp_point()[1], [0, 1, 0], atol=1e-12)  # from above
    box = load_scene(SCENES / "box_edge.yaml")
    np.testing.assert_allclose(box.grasp_object.params["size"], [0.17, 0.03, 0.24])
    skel = load_scene(SCENES / "glass_skeleton.yaml")
    assert skel.body.kind == "skeleton" and skel.body.frame == 0
    assert skel.body.skeleton == (REPO / "mocap_samples" / "reach.bvh").resolve()
    far = load_scene(SCENES / "out_of_reach.yaml")
    assert np.linalg.norm(far.grasp_object.position - anthropometric_shoulder(1.7, "right")) > 1.5


def test_pen_lies_along_x_and_is_pinched_from_above():
    pen = load_scene(SCENES / "pen.yaml")
    obj = pen.grasp_object
    np.testing.assert_allclose(obj.axis, [1, 0, 0], atol=1e-12)
    point, normal = pen.grasp_point()
    np.testing.assert_allclose(normal, [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(point, obj.position + [0.02, 0.005, 0.0], atol=1e-12)


def test_full_example_in_the_docs_loads():
    text = (REPO / "docs" / "scene-format.md").read_text(encoding="utf-8")
    block = text.split("## Full example", 1)[1].split("```yaml", 1)[1].split("```", 1)[0]
    scene = scene_from_dict(yaml.safe_load(block))
    assert len(scene.objects) == 2 and scene.solver.max_iterations == 200


def test_defaults():
    s = scene_from_dict(base())
    assert s.candidates.axes == ("Y", "Z")
    assert s.candidates.range_degrees == pytest.approx((-90, 90))
    assert s.candidates.step_degrees == pytest.approx(15)
    assert (s.solver.method, s.solver.scan, s.solver.basins) == ("robust", 72, 3)
    assert s.solver.tolerance == 1e-6
    assert s.cost.preset == "marler2009" and s.cost.weights == DEFAULT_WEIGHTS
    assert s.output.json and s.output.bvh and s.output.render is None
    assert s.output.directory == (Path.cwd() / "out").resolve()
    np.testing.assert_array_equal(s.objects[0].rotation, np.eye(3))
    assert s.grasp.point.coords == {"height": 0.0, "angle": pytest.approx(np.pi)}


def test_partial_weights_keep_the_other_defaults():
    d = base()
    d["cost"] = {"weights": {"density": 0.5}}
    assert scene_from_dict(d).cost.weights == {**DEFAULT_WEIGHTS, "density": 0.5}


# ----------------------------------------------------------------- units
def in_unit(data: dict, factor: float, unit: str) -> dict:
    d = copy.deepcopy(data)
    d["units"] = unit
    d["body"]["stature"] *= factor
    for o in d["objects"]:
        o["position"] = [x * factor for x in o["position"]]
        for k in ("radius", "height", "length"):
            if k in o:
                o[k] *= factor
    return d


@pytest.mark.parametrize(("factor", "unit"), [(100, "cm"), (1000, "mm")])
def test_cm_and_mm_give_the_same_scene_as_m(factor, unit):
    d = base()
    d["grasp"]["point"] = {"surface": {"height": 0.03, "angle": 90}}
    m = scene_from_dict(d)
    other_data = in_unit(d, factor, unit)
    other_data["grasp"]["point"]["surface"]["height"] = 0.03 * factor
    other = scene_from_dict(other_data)
    assert other.units == unit and other == m
    assert other.body.stature == pytest.approx(1.70)
    assert other.grasp.point.coords["height"] == pytest.approx(0.03)


def test_near_point_and_box_size_are_converted():
    d = in_unit(base(), 100, "cm")
    d["objects"].append({"name": "box", "shape": "box", "position": [0, 100, 30],
                         "size": [10, 20, 30]})  # fmt: skip
    d["grasp"] = {"object": "box", "type": "PMF", "point": {"near": [0, 100, 10]}}
    s = scene_from_dict(d)
    np.testing.assert_allclose(s.objects[2].params["size"], [0.1, 0.2, 0.3])
    np.testing.assert_allclose(s.grasp.point.near, [0, 1.0, 0.1])


@pytest.mark.parametrize(
    ("unit", "key", "value", "match"),
    [
        ("m", "stature", 175, r"body\.stature: 175 m .*cm rather than m"),
        ("cm", "stature", 1.75, r"body\.stature: 1\.75 cm .*m rather than cm"),
        ("m", "radius", 3, r"objects\[0\]\.radius: 3 m .*cm or mm rather than m"),
        ("mm", "radius", 0.04, r"objects\[0\]\.radius: 0\.04 mm"),
    ],
)
def test_suspicious_units_warn(unit, key, value, match):
    d = in_unit(base(), {"m": 1, "cm": 100, "mm": 1000}[unit], unit)
    if key == "stature":
        d["body"]["stature"] = value
    else:
        d["objects"][0]["radius"] = value
    with pytest.warns(SceneUnitWarning, match=match):
        scene_from_dict(d)


def test_unit_warning_is_a_romkit_warning():
    assert issubclass(SceneUnitWarning, RomkitWarning)


def test_scene_error_pickles():
    import pickle

    err = errors(broken("objects.1.radius", -0.02))
    again = pickle.loads(pickle.dumps(err))
    assert str(again) == str(err) and again.key == err.key and again.problems == err.problems


# ------------------------------------------------------------ validation
def test_error_format_names_file_and_key_path():
    d = base()
    d["objects"][1]["radius"] = -0.02
    err = errors(d)
    assert str(err) == "scene.yaml: objects[1].radius: expected a positive number, got -0.02"
    assert err.path == "scene.yaml" and err.key == "objects[1].radius"
    assert isinstance(err, ValueError)


def test_every_problem_is_listed_on_its_own_line():
    d = base()
    d["objects"][1]["radius"] = -0.02
    d["grasp"]["typo"] = 1
    d["solver"] = {"scan": "many"}
    err = errors(d)
    lines = str(err).splitlines()
    assert lines == [
        "scene.yaml: objects[1].radius: expected a positive number, got -0.02",
        "scene.yaml: grasp.typo: unknown key; expected one of object, type, point",
        "scene.yaml: solver.scan: expected an integer from 3 to 720, got 'many'",
    ]
    assert err.key == "objects[1].radius"


def broken(path: str, value: object) -> dict:
    """`base()` with the value at a dotted path (list items as numbers) replaced."""
    d = base()
    *parents, last = [int(p) if p.isdigit() else p for p in path.split(".")]
    node = d
    for p in parents:
        node = node[p]
    if value is KeyError:
        del node[last]
    else:
        node[last] = value
    return d


@pytest.mark.parametrize(
    ("path", "value", "key", "message"),
    [
        # wrong type
        ("units", "inch", "units", "expected one of m, cm, mm, got 'inch'"),
        ("body.stature", "tall", "body.stature", "expected a positive number, got 'tall'"),
        ("body.mass", True, "body.mass", "expected a positive number, got true"),
        ("objects", {"name": "mug"}, "objects", "expected a list of objects, got a mapping"),
        ("objects.0.position", [0, 1], "objects[0].position", "expected a point [x, y, z]"),
        ("objects.0.name", 3, "objects[0].name", "expected a non-empty string, got 3"),
        ("candidates", {"step": "big"}, "candidates.step", "expected a positive number"),
        ("solver", {"basins": 1.5}, "solver.basins", "expected an integer from 1 to 10, got 1.5"),
        ("output", {"json": "yes"}, "output.json", "expected true or false, got 'yes'"),
        # bad values
        ("objects.1.radius", -0.02, "objects[1].radius", "expected a positive number, got -0.02"),
        ("objects.0.height", 0, "objects[0].height", "expected a positive number, got 0"),
        ("objects.0.shape", "cone", "objects[0].shape", "expected one of sphere, cylinder"),
        ("objects.1.name", "mug", "objects[1].name", "duplicate name 'mug' (also objects[0])"),
        ("candidates", {"axes": ["X"]}, "candidates.axes", "expected a list of Y and/or Z"),
        ("candidates", {"range": [90, -90]}, "candidates.range", "low <= high"),
        ("solver", {"method": "newton"}, "solver.method", "expected one of robust, golden"),
        ("cost", {"preset": "x"}, "cost.preset", "expected one of marler2009, seed"),
        ("cost", {"weights": {"density": -1}}, "cost.weights.density", "a number >= 0"),
        # unknown keys
        ("grasp.typo", 1, "grasp.typo", "unknown key; expected one of object, type, point"),
        ("objects.1.height", 0.1, "objects[1].height",
         "unknown key; expected one of name, shape, position, orientation, radius"),
        ("speed", 1, "speed", "unknown key; expected one of units, body, rom, objects"),
        ("cost", {"weights": {"comfort": 1}}, "cost.weights.comfort", "unknown key"),
        # grasp
        ("grasp.object", "cup", "grasp.object", "no object named 'cup'; objects are mug, ball"),
        ("grasp.type", "PoX", "grasp.type",
         "expected one of PoS, PoH, PoI, Lat, Tpd, Tip, PMF, CMF, PE, got 'PoX'"),
        ("grasp.point", {"surface": {"angle": 0, "height": 0.2}}, "grasp.point.surface.height",
         "expected a number from -0.05 to 0.05, got 0.2"),
        ("grasp.point", {"surface": {"polar": 0}}, "grasp.point.surface.polar", "unknown key"),
        ("grasp.point", {"surface": {"height": 0}}, "grasp.point.surface.angle", "missing"),
        ("grasp.point", {"near": [0, 1, 0], "surface": {}}, "grasp.point",
         "expected exactly one of surface, near"),
        ("grasp.point", KeyError, "grasp.point", "missing (required)"),
        # bad orientation
        ("objects.0.orientation", {"quaternion": [0, 0, 0, 0]}, "objects[0].orientation.quaternion",
         "expected a non-zero quaternion, got [0, 0, 0, 0]"),
        ("objects.0.orientation", {"quaternion": [0, 0, 1]}, "objects[0].orientation.quaternion",
         "expected a quaternion [x, y, z, w], got [0, 0, 1]"),
        ("objects.0.orientation", {"euler": [0, 0, 90]}, "objects[0].orientation.sequence",
         "missing (required with euler"),
        ("objects.0.orientation", {"euler": [0, 0, 90], "sequence": "XyZ"},
         "objects[0].orientation.sequence", "expected 1 to 3 axes"),
        ("objects.0.orientation", {"euler": [0, 90], "sequence": "XYZ"},
         "objects[0].orientation.euler", "expected 3 angles, got [0, 90]"),
        ("objects.0.orientation", {"quaternion": [0, 0, 0, 1], "euler": [0, 0, 0]},
         "objects[0].orientation", "expected exactly one of quaternion, euler"),
        ("objects.0.orientation", "upright", "objects[0].orientation", "expected a mapping"),
        # missing body
        ("body", KeyError, "body", "missing (required)"),
        ("body", {}, "body", "expected either skeleton (and frame) or stature, mass and sex"),
        ("body.sex", KeyError, "body.sex", "missing (an anthropometric body needs"),
        ("body.frame", 3, "body.frame", "only allowed with skeleton"),
        ("body", {"skeleton": "nowhere.bvh"}, "body.skeleton", "file not found"),
        ("rom", "nowhere.npz", "rom", "file not found"),
    ],
)  # fmt: skip
def test_each_error_names_its_key_path(path, value, key, message):
    err = errors(broken(path, value))
    assert key in keys(err), str(err)
    line = next(m for k, m in err.problems if k == key)
    assert message in line, line
    assert f"scene.yaml: {key}: {line}" in str(err).splitlines()


def test_skeleton_body_relative_to_base_dir():
    d = base()
    d["body"] = {"skeleton": "../reach.bvh", "frame": 2, "arm": "left"}
    s = scene_from_dict(d, base_dir=SCENES)
    assert s.body.skeleton == (REPO / "mocap_samples" / "reach.bvh").resolve()
    assert (s.body.frame, s.body.mass, s.body.sex, s.arm_side) == (2, 70.0, "male", "left")
    err = errors({**d, "body": {"skeleton": "../reach.bvh", "frame": -1, "stature": 1.7}},
                 base_dir=SCENES)  # fmt: skip
    assert keys(err) == ["body.stature", "body.frame"]


def test_scene_must_be_a_mapping():
    for data, got in ((None, "an empty file"), ([1, 2], "[1, 2]")):
        err = errors(data)
        assert err.key == "" and str(err).startswith("scene.yaml: expected a mapping")
        assert str(err).endswith(got)


# --------------------------------------------------------------- YAML files
def write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "scene.yaml"
    p.write_text(text, encoding="utf-8")
    return p


def test_python_tags_are_refused(tmp_path):
    p = write(tmp_path, "units: !!python/object/apply:os.system ['echo hacked']\n")
    with pytest.raises(SceneError, match=r"line 1: not valid YAML.*python/object/apply") as info:
        load_scene(p)
    assert info.value.path == str(p)


def test_invalid_yaml_gives_the_line(tmp_path):
    p = write(tmp_path, "units: m\nbody: {stature: 1.7\n")
    with pytest.raises(SceneError, match=r"scene\.yaml: line \d+: not valid YAML"):
        load_scene(p)


def test_file_errors_name_the_file(tmp_path):
    p = write(tmp_path, yaml.safe_dump(broken("objects.1.radius", -0.02)))
    with pytest.raises(SceneError) as info:
        load_scene(p)
    assert str(info.value) == f"{p}: objects[1].radius: expected a positive number, got -0.02"


def test_yaml_11_exponent_without_dot_is_a_number(tmp_path):
    text = yaml.safe_dump(base()) + "solver: {tolerance: 1e-8}\n"
    assert load_scene(write(tmp_path, text)).solver.tolerance == 1e-8


def test_paths_relative_to_the_scene_file(tmp_path):
    d = base()
    d["output"] = {"directory": "results", "render": "grasp.png"}
    (tmp_path / "model.npz").write_bytes(b"")
    d["rom"] = "model.npz"
    s = load_scene(write(tmp_path, yaml.safe_dump(d)))
    assert s.output.directory == (tmp_path / "results").resolve()
    assert s.rom == (tmp_path / "model.npz").resolve() and s.output.render == "grasp.png"


# -------------------------------------------------------------- orientation
def test_quaternion_is_normalised_and_matches_euler():
    d = base()
    d["objects"][0]["orientation"] = {"quaternion": [0, 2 * np.sin(np.pi / 8), 0,
                                                     2 * np.cos(np.pi / 8)]}  # fmt: skip
    q = scene_from_dict(d).objects[0]
    d["objects"][0]["orientation"] = {"euler": [45], "sequence": "Y"}
    e = scene_from_dict(d).objects[0]
    d["objects"][0]["orientation"] = {"euler": [0, np.pi / 4, 0], "sequence": "xyz",
                                      "degrees": False}  # fmt: skip
    r = scene_from_dict(d).objects[0]
    want = Rotation.from_euler("Y", 45, degrees=True).as_matrix()
    for o in (q, e, r):
        np.testing.assert_allclose(o.rotation, want, atol=1e-12)


def test_intrinsic_and_extrinsic_sequences():
    d = base()
    d["objects"][0]["orientation"] = {"euler": [30, 40, 50], "sequence": "ZXY"}
    intr = scene_from_dict(d).objects[0].rotation
    np.testing.assert_allclose(intr, Rotation.from_euler("ZXY", [30, 40, 50], True).as_matrix())
    d["objects"][0]["orientation"]["sequence"] = "zxy"
    extr = scene_from_dict(d).objects[0].rotation
    np.testing.assert_allclose(extr, Rotation.from_euler("zxy", [30, 40, 50], True).as_matrix())
    assert not np.allclose(intr, extr)


def test_arrays_are_read_only():
    s = scene_from_dict(base())
    with pytest.raises(ValueError):
        s.objects[0].position[0] = 1.0


# ------------------------------------------------------------ surface points
def test_surface_coordinates_conventions():
    d = base()
    d["objects"][0]["orientation"] = {"euler": [90], "sequence": "X"}  # axis -> world +Z
    for coords, point, normal in [
        ({"height": 0.02, "angle": 0}, [-0.2, 0.96, 0.32], [0, -1, 0]),  # local +Z -> world -Y
        ({"height": 0.0, "angle": 90}, [-0.16, 1.0, 0.3], [1, 0, 0]),  # local +X stays +X
        ({"cap": "top", "radius_fraction": 0.5, "angle": 90}, [-0.18, 1.0, 0.35], [0, 0, 1]),
    ]:
        d["grasp"]["point"] = {"surface": coords}
        p, n = scene_from_dict(d).grasp_point()
        np.testing.assert_allclose(p, point, atol=1e-12)
        np.testing.assert_allclose(n, normal, atol=1e-12)


def test_capsule_cap_and_box_face_points():
    d = base()
    d["objects"] = [
        {"name": "c", "shape": "capsule", "position": [0, 1, 0], "radius": 0.01, "length": 0.1},
        {"name": "b", "shape": "box", "position": [0, 1, 0], "size": [0.2, 0.4, 0.6]},
    ]
    d["grasp"] = {"object": "c", "type": "Tip", "point": {"surface": {"t": 0.06, "angle": 0}}}
    p, n = scene_from_dict(d).grasp_point()
    # The pole of the top cap (the radial part there is a square root of a rounding error).
    np.testing.assert_allclose(p, [0, 1.06, 0], atol=1e-8)
    np.testing.assert_allclose(n, [0, 1, 0], atol=1e-6)
    d["grasp"]["point"]["surface"]["t"] = 0.055  # on the cap, 60 deg from the pole
    p, n = scene_from_dict(d).grasp_point()
    np.testing.assert_allclose(n, [0, 0.5, np.sqrt(3) / 2], atol=1e-12)
    np.testing.assert_allclose(p, [0, 1.05, 0] + 0.01 * n, atol=1e-12)
    d["grasp"] = {"object": "b", "type": "Lat",
                  "point": {"surface": {"face": "-y", "u": 0.1, "v": 0.05}}}  # fmt: skip
    p, n = scene_from_dict(d).grasp_point()
    np.testing.assert_allclose(p, [0.05, 0.8, 0.1], atol=1e-12)  # y face: u along z, v along x
    np.testing.assert_allclose(n, [0, -1, 0])
    d["grasp"]["point"]["surface"]["u"] = 0.31
    assert "grasp.point.surface.u" in keys(errors(d))


@needs_primitives
@pytest.mark.parametrize("name", EXAMPLES)
def test_to_primitive_agrees_with_surface_point(name):
    scene = load_scene(SCENES / name)
    prim = scene.grasp_object.to_primitive()
    assert prim.kind == scene.grasp_object.shape
    if scene.grasp.point.kind == "surface":
        p, n = scene.grasp_point()
        q, m = prim.surface_point(**scene.grasp.point.coords)
        np.testing.assert_allclose(p, q, atol=1e-12)
        np.testing.assert_allclose(n, m, atol=1e-12)
        assert prim.signed_distance(p) == pytest.approx(0.0, abs=1e-12)
    else:
        p, n = scene.grasp_point()
        assert prim.signed_distance(p) == pytest.approx(0.0, abs=1e-12)


# --------------------------------------------------------------- round trip
@pytest.mark.parametrize("name", EXAMPLES)
def test_round_trip_to_dict(name, tmp_path):
    scene = load_scene(SCENES / name)
    data = scene.to_dict()
    again = scene_from_dict(data)
    assert again == scene and again.path is None and again.units == "m"
    text = yaml.safe_dump(data)  # plain data only
    assert not re.search(r"!!python", text)
    assert load_scene(write(tmp_path, text)) == scene


def test_equality_notices_differences():
    a = scene_from_dict(base())
    d = base()
    d["objects"][0]["radius"] = 0.041
    assert scene_from_dict(d) != a
    d = base()
    d["grasp"]["type"] = "PoH"
    assert scene_from_dict(d) != a


def test_anthropometric_shoulder():
    np.testing.assert_allclose(anthropometric_shoulder(1.70, "right"), [-0.2193, 1.3906, 0])
    np.testing.assert_allclose(anthropometric_shoulder(2.0, "left"), [0.258, 1.636, 0])
    s = scene_from_dict(base())
    np.testing.assert_allclose(s.body.shoulder("left"), anthropometric_shoulder(1.7, "left"))
    with pytest.raises(ValueError, match="side"):
        anthropometric_shoulder(1.7, "middle")
