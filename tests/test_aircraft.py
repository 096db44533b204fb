"""ARES-C definition: validation, geometry, morphing kinematics and mass properties."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
import yaml

from perchpipe.aircraft import airframe as aircraft
from perchpipe.aircraft import schema as aircraft_schema
from perchpipe.tools import strict_yaml

ARES = Path(__file__).resolve().parents[1] / "config" / "aircraft" / "ares_c.yaml"


@pytest.fixture(scope="module")
def ares():
    return aircraft.load_aircraft(ARES)


def test_stand_in_matches_spec(ares):
    """Spec §2.1 stand-in: m = 4.08 kg, b = 2 m, S ≈ 0.70 m², c̄ ≈ 0.40 m, I_y ≈ 0.37 kg m²."""
    wing = aircraft.wing_planform(ares.wing)
    assert ares.weight_N == pytest.approx(40.0, rel=1e-3)
    assert wing.span == 2.0
    assert wing.area == pytest.approx(0.70, rel=0.02)
    assert wing.mean_aerodynamic_chord == pytest.approx(0.40, rel=0.05)
    tail = aircraft.tail_planform(ares.tail)
    assert tail.area == pytest.approx(ares.tail.area_m2, rel=1e-9)
    props = aircraft.mass_properties(ares, np.radians(ares.nominal["boom_deg"]), body_cg_x_m=0.15)
    assert float(props.Iy_kgm2) == pytest.approx(0.37, rel=0.1)


def test_chord_is_continuous(ares):
    y = np.linspace(0.0, 1.0, 20001)
    c = aircraft.wing_chord(ares.wing, y)
    assert np.max(np.abs(np.diff(c))) < 1e-3
    assert c[0] == ares.wing.center_body_chord_m and c[-1] == pytest.approx(ares.wing.tip_chord_m)


def test_tail_position_follows_boom(ares):
    x, z = aircraft.tail_position(ares.tail, np.radians([0.0, 45.0, -15.0]))
    length = ares.tail.boom_length_m
    assert x[0] == pytest.approx(ares.tail.hinge_x_m + length)
    assert z[1] < 0.0 < z[2]  # boom down positive
    np.testing.assert_allclose(np.hypot(x - ares.tail.hinge_x_m, z - ares.tail.hinge_z_m), length)


def test_mass_property_derivatives_match_finite_differences(ares):
    boom = np.radians(np.linspace(-15.0, 90.0, 8))
    h = 1e-6
    p = aircraft.mass_properties(ares, boom, 0.2)
    plus, minus = aircraft.mass_properties(ares, boom + h, 0.2), aircraft.mass_properties(ares, boom - h, 0.2)
    np.testing.assert_allclose(p.dIy_dboom_kgm2, (plus.Iy_kgm2 - minus.Iy_kgm2) / (2 * h), rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(p.dx_cg_dboom_m, (plus.x_cg_m - minus.x_cg_m) / (2 * h), rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(p.dz_cg_dboom_m, (plus.z_cg_m - minus.z_cg_m) / (2 * h), rtol=1e-6, atol=1e-9)


def test_parallel_axis_inertia_independent_reference(ares):
    """Point masses summed directly about the c.g. (no shared formula with the module)."""
    b = np.radians(30.0)
    t, m = ares.tail, ares.mass
    body = ares.mass_kg - m.tail_mass_kg - m.boom_mass_kg
    pts = [(body, 0.2, m.body_cg_z_m)]
    # Boom as 2000 point masses along its length (tends to the rod's inertia).
    s = (np.arange(2000) + 0.5) / 2000 * t.boom_length_m
    pts += [(m.boom_mass_kg / 2000, t.hinge_x_m + si * np.cos(b), t.hinge_z_m - si * np.sin(b)) for si in s]
    pts.append((m.tail_mass_kg, t.hinge_x_m + t.boom_length_m * np.cos(b), t.hinge_z_m - t.boom_length_m * np.sin(b)))
    mass = np.array([p[0] for p in pts])
    x = np.array([p[1] for p in pts])
    z = np.array([p[2] for p in pts])
    xc, zc = np.sum(mass * x) / mass.sum(), np.sum(mass * z) / mass.sum()
    iy = m.body_iy_kgm2 + np.sum(mass * ((x - xc) ** 2 + (z - zc) ** 2))
    props = aircraft.mass_properties(ares, b, 0.2)
    assert float(props.x_cg_m) == pytest.approx(xc, rel=1e-12)
    assert float(props.Iy_kgm2) == pytest.approx(iy, rel=1e-6)


def test_bad_definitions_name_the_key():
    data = yaml.safe_load(ARES.read_text())
    bad = {**data, "wing": {**data["wing"], "tip_chord_m": -0.1}}
    with pytest.raises(aircraft.AircraftError, match="aircraft: wing.tip_chord_m: "):
        aircraft.aircraft_from_mapping(bad)
    with pytest.raises(aircraft.AircraftError, match="aircraft: wing.tip_chord_m: "):
        aircraft.wing_from_mapping(bad["wing"])
    missing = {k: v for k, v in data.items() if k != "tail"}
    with pytest.raises(aircraft.AircraftError, match="aircraft: tail: missing required key"):
        aircraft.aircraft_from_mapping(missing)
    flap = {**data, "wing": {**data["wing"], "flaperon": {"inner_y_m": 0.9, "outer_y_m": 0.5}}}
    with pytest.raises(aircraft.AircraftError, match="wing.flaperon: inner_y_m = 0.9 m must be less than outer"):
        aircraft.aircraft_from_mapping(flap)


# --- the aircraft file's schema and cross-field checks (issue 16 item 2) ------------------------

DELETE = object()


def edited(*edits: tuple[str, object]) -> dict:
    """The shipped definition with ``(dotted key, value)`` edits; DELETE removes the key."""
    data = copy.deepcopy(yaml.safe_load(ARES.read_text()))
    for key, value in edits:
        *parents, last = key.split(".")
        node = data
        for part in parents:
            node = node[part]
        if value is DELETE:
            del node[last]
        else:
            node[last] = value
    return data


def write_plane(tmp_path: Path, content: dict | str) -> Path:
    path = tmp_path / "my_plane.yaml"
    path.write_text(content if isinstance(content, str) else yaml.safe_dump(content, sort_keys=False))
    return path


def problems_of(path: Path) -> aircraft.AircraftError:
    with pytest.raises(aircraft.AircraftError) as info:
        aircraft.load_aircraft(path)
    return info.value


# (edit, key the message names, words of the reason); each was accepted, or failed without
# naming the file and key, before the aircraft file had a schema.
DEFECTS = {
    "gravity_negative": (("gravity_mps2", -9.8), "gravity_mps2", "-9.8 is less than the minimum of 1"),
    "static_margin_percent": (("mass.static_margin", 5), "mass.static_margin", "5 is greater than the maximum of 0.5"),
    "station_outside_semispan": (
        ("wing.airfoils.wing_tip", 1.5),
        "wing.airfoils.wing_tip",
        "station 1.5 m is outside the semispan [0, span_m/2 = 1 m]",
    ),
    "station_negative": (("wing.airfoils.wing_tip", -0.5), "wing.airfoils.wing_tip", "less than the minimum of 0"),
    "limits_string": (("limits.elevator_deg", "wide"), "limits.elevator_deg", "'wide' is not of type 'array'"),
    "tail_mass_string": (("mass.tail_mass_kg", "heavy"), "mass.tail_mass_kg", "'heavy' is not of type 'number'"),
    "unknown_key": (("wing.spann_m", 2.0), "wing", "unknown key 'spann_m'; did you mean 'span_m'? (allowed: span_m, "),
    "missing_key": (("tail.area_m2", DELETE), "tail.area_m2", "missing required key"),
    "missing_rate": (("limits.rate_dps.boom", DELETE), "limits.rate_dps.boom", "missing required key"),
    "limits_unordered": (
        ("limits.boom_deg", [90.0, -15.0]),
        "limits.boom_deg",
        "range [90.0, -15.0] is not ordered: need lo < hi",
    ),
    "limits_one_item": (
        ("limits.elevator_deg", [-20.0]),
        "limits.elevator_deg",
        "[-20.0] has 1 item, needs exactly 2 ([lo, hi])",
    ),
    "nominal_outside_limits": (
        ("nominal.elevator_deg", 25.0),
        "nominal.elevator_deg",
        "25.0 deg is outside limits.elevator_deg = [-20.0, 20.0]",
    ),
    "negative_mass": (
        ("mass.boom_mass_kg", -0.1),
        "mass.boom_mass_kg",
        "-0.1 is less than or equal to the minimum of 0",
    ),
    "zero_tail_mass": (
        ("mass.tail_mass_kg", 0.0),
        "mass.tail_mass_kg",
        "0.0 is less than or equal to the minimum of 0",
    ),
    "negative_inertia": (("mass.body_iy_kgm2", -0.05), "mass.body_iy_kgm2", "less than or equal to the minimum of 0"),
    "bool_for_number": (("tail.efficiency", True), "tail.efficiency", "True is not of type 'number'"),
    "nan": (("tail.taper", float("nan")), "tail.taper", "must be a finite number, got nan"),
    "efficiency_above_range": (("tail.efficiency", 1.5), "tail.efficiency", "greater than the maximum of 1.2"),
    "zero_rate": (
        ("limits.rate_dps.elevator", 0.0),
        "limits.rate_dps.elevator",
        "less than or equal to the minimum of 0",
    ),
    "flaperon_beyond_tip": (
        ("wing.flaperon.outer_y_m", 1.2),
        "wing.flaperon.outer_y_m",
        "1.2 m is beyond the semispan span_m/2 = 1 m",
    ),
    "body_wider_than_span": (
        ("wing.center_body_semispan_m", 1.25),
        "wing.center_body_semispan_m",
        "1.25 m must be less than the semispan span_m/2 = 1 m",
    ),
    "name_not_string": (("name", 12), "name", "12 is not of type 'string'"),
}


@pytest.mark.parametrize(("edit", "key", "reason"), DEFECTS.values(), ids=DEFECTS.keys())
def test_defect_is_an_error_naming_file_and_key(tmp_path, edit, key, reason):
    path = write_plane(tmp_path, edited(edit))
    err = problems_of(path)
    assert any(line.startswith(f"{path}: {key}: ") and reason in line for line in err.errors), err.errors
    # the workflow's call (a mapping and the file's name) says the same
    with pytest.raises(aircraft.AircraftError) as info:
        aircraft.aircraft_from_mapping(edited(edit), where="config/aircraft/my_plane.yaml")
    assert info.value.errors == tuple(line.replace(str(path), "config/aircraft/my_plane.yaml") for line in err.errors)


def test_all_schema_errors_reported_at_once_sorted(tmp_path):
    path = write_plane(
        tmp_path,
        edited(
            ("gravity_mps2", -9.8),
            ("mass.tail_mass_kg", "heavy"),
            ("tail.area_m2", DELETE),
            ("limits.elevator_deg", "wide"),
            ("wing.spann_m", 2.0),
            ("nominal.boom_deg", "x"),
        ),
    )
    err = problems_of(path)
    keys = [line[len(f"{path}: ") :].split(":")[0] for line in err.errors]
    assert keys == [
        "gravity_mps2",
        "limits.elevator_deg",
        "mass.tail_mass_kg",
        "nominal.boom_deg",
        "tail.area_m2",
        "wing",
    ]
    assert str(err) == "\n".join(err.errors)
    assert all(line.startswith(f"{path}: ") for line in err.errors)


def test_all_cross_field_errors_reported_at_once(tmp_path):
    path = write_plane(
        tmp_path,
        edited(
            ("wing.airfoils.wing_tip", 1.5),
            ("limits.boom_deg", [90.0, -15.0]),
            ("nominal.elevator_deg", 25.0),
            ("mass.tail_mass_kg", 4.0),
        ),
    )
    keys = [line[len(f"{path}: ") :].split(":")[0] for line in problems_of(path).errors]
    assert keys == ["limits.boom_deg", "mass", "nominal.elevator_deg", "wing.airfoils.wing_tip"]
    # with schema errors elsewhere: the cross-field checks of the schema-valid sections still run
    path = write_plane(
        tmp_path,
        edited(
            ("wing.airfoils.wing_tip", 1.5), ("nominal.elevator_deg", 25.0), ("mass.body_iy_kgm2", -0.05), ("extra", 1)
        ),
    )
    errors = problems_of(path).errors
    assert errors[0].startswith(
        f"{path}: unknown key 'extra' (allowed: name, mass_kg, gravity_mps2, parasite_drag_coefficient, "
        "lift_dependent_drag_factor, "
    )
    keys = [line[len(f"{path}: ") :].split(":")[0] for line in errors[1:]]
    assert keys == ["mass.body_iy_kgm2", "nominal.elevator_deg", "wing.airfoils.wing_tip"]
    # ... but not those that read an invalid section
    path = write_plane(tmp_path, edited(("limits.elevator_deg", "wide"), ("nominal.elevator_deg", 25.0)))
    assert problems_of(path).errors == (f"{path}: limits.elevator_deg: 'wide' is not of type 'array'",)


def test_duplicate_key_names_file_and_line(tmp_path):
    lines = ARES.read_text().splitlines(keepends=True)
    at = next(i for i, line in enumerate(lines) if line.startswith("  span_m:"))
    lines.insert(at + 1, "  span_m: 3.0\n")
    path = write_plane(tmp_path, "".join(lines))
    err = problems_of(path)
    assert str(err) == f"{path}:{at + 2}: duplicate key 'span_m' (first defined on line {at + 1})"


def test_yaml_syntax_error_names_file_and_line(tmp_path):
    lines = ARES.read_text().splitlines(keepends=True)
    at = next(i for i, line in enumerate(lines) if line.startswith("  tip_chord_m:"))
    lines[at] = "  tip_chord_m: 0.20: 0.3\n"
    path = write_plane(tmp_path, "".join(lines))
    assert str(problems_of(path)).startswith(f"{path}:{at + 1}: YAML syntax error: mapping values are not allowed here")


def test_shipped_aircraft_files_pass():
    for path in sorted(ARES.parent.glob("*.yaml")):
        data = aircraft.read_aircraft_file(path)
        assert data == yaml.safe_load(path.read_text())
        assert aircraft.aircraft_from_mapping(data, where=str(path)).name


def test_integers_are_strict_and_numbers_exclude_bools():
    """No aircraft key is an integer yet; one added later rejects 4.0 (plain jsonschema accepts it)."""
    integer = aircraft_schema.StrictValidator({"type": "integer"})
    assert integer.is_valid(4) and not integer.is_valid(4.0) and not integer.is_valid(True)
    number = aircraft_schema.StrictValidator({"type": "number"})
    assert number.is_valid(4) and number.is_valid(4.5) and not number.is_valid(False)
    assert not number.is_valid(float("inf"))


def test_schema_is_complete():
    """Valid draft 2020-12; every key has a description and a type; every fixed object is closed."""
    schema = aircraft_schema.schema()
    aircraft_schema.StrictValidator.check_schema(schema)
    defs = schema["$defs"]

    def walk(node, path):
        node = {**defs[node["$ref"].rsplit("/", 1)[-1]], **node} if "$ref" in node else node
        assert node.get("description"), path
        assert node.get("type"), path
        if node["type"] == "object":
            assert node.get("additionalProperties") is False or "properties" not in node, path
            assert set(node.get("required", ())) == set(node.get("properties", {})), path
            for name, sub in node.get("properties", {}).items():
                walk(sub, f"{path}.{name}")
            if isinstance(node.get("additionalProperties"), dict):
                walk(node["additionalProperties"], f"{path}.<name>")

    walk(schema, "aircraft")


@pytest.mark.parametrize(
    ("text", "line", "reason"),
    [
        ("a: 1\nb:\n  c: 2\n  c: 3\n", 4, "duplicate key 'c' (first defined on line 3)"),
        ("{a: 1, a: 2}\n", 1, "duplicate key 'a' (first defined on line 1)"),
        ("a: [1, 2\nb: 3\n", 2, "YAML syntax error: expected ',' or ']'"),
        ("", 1, "expected a mapping of keys at the top level, got an empty document"),
        ("- 1\n", 1, "expected a mapping of keys at the top level, got a list"),
        ("a: 1\nb: \x07\n", 2, "YAML syntax error: unacceptable character #x0007"),
    ],
)
def test_strict_yaml_errors(text, line, reason):
    with pytest.raises(strict_yaml.YAMLFileError) as info:
        strict_yaml.loads_yaml(text, name="f.yaml")
    assert (info.value.file, info.value.line) == ("f.yaml", line)
    assert str(info.value).startswith(f"f.yaml:{line}: {reason}")
    assert isinstance(info.value, ValueError)


def test_strict_yaml_keeps_merge_keys_and_names_the_file(tmp_path):
    assert strict_yaml.loads_yaml("b: &b {x: 1, y: 2}\nd:\n  <<: *b\n  x: 3\n") == {
        "b": {"x": 1, "y": 2},
        "d": {"x": 3, "y": 2},
    }
    path = tmp_path / "c.yaml"
    path.write_text("a: 1\na: 2\n")
    with pytest.raises(strict_yaml.YAMLFileError, match=r"^config/c.yaml:2: duplicate key 'a'"):
        strict_yaml.load_yaml(path, name="config/c.yaml")
    with pytest.raises(strict_yaml.YAMLFileError, match="cannot read the file"):
        strict_yaml.load_yaml(tmp_path / "missing.yaml")
