"""The checks the workflow runs on the config before any job (perchpipe.tools.preflight).

Each test here failed on the code before issue 16: Snakemake's validate() accepted ``4.0`` for
an integer, nothing checked the files the config names (a missing polar file was ignored while
its Parquet existed), an unknown NeuralFoil name failed only inside its job, and a duplicate
YAML key silently kept the last value.
"""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

from perchpipe.tools import preflight
from perchpipe.tools.strict_yaml import load_yaml

REPO = Path(__file__).resolve().parents[1]
SCHEMA = load_yaml(REPO / "workflow" / "schemas" / "config.schema.yaml")


@pytest.fixture(scope="module")
def default_config() -> dict:
    """config/config.yaml with the schema's defaults filled in, as the workflow sees it."""
    from snakemake.utils import validate

    cfg = load_yaml(REPO / "config" / "config.yaml")
    validate(cfg, str(REPO / "workflow" / "schemas" / "config.schema.yaml"))
    return cfg


def test_default_config_passes(default_config: dict) -> None:
    preflight.check_config(default_config, SCHEMA, base_dir=REPO)


def test_named_files_follow_the_schema_annotation(default_config: dict) -> None:
    cfg = copy.deepcopy(default_config)
    cfg["airfoils"]["plate"] = {"source": "file", "path": "resources/polars/thin_plate_sample.csv", "name": "a label"}
    found = {(n.key, n.value, n.kind) for n in preflight.named_files(cfg, SCHEMA)}
    assert ("aircraft", cfg["aircraft"], "file") in found
    assert ("airfoils.plate.path", "resources/polars/thin_plate_sample.csv", "file") in found
    assert ("airfoils.wing_root.name", cfg["airfoils"]["wing_root"]["name"], "airfoil") in found
    # the name of a file polar is a label (the if/then branch of source: neuralfoil does not apply)
    assert not any(key == "airfoils.plate.name" for key, _, _ in found)


@pytest.mark.parametrize(
    ("edit", "words"),
    [
        (
            lambda c: c["airfoils"].update(plate={"source": "file", "path": "resources/polars/nope.csv"}),
            ["airfoils.plate.path", "resources/polars/nope.csv", "no such file"],
        ),
        (
            lambda c: c["airfoils"]["wing_tip"].update(name="coords/missing_tip.dat"),
            ["airfoils.wing_tip.name", "coords/missing_tip.dat", "no such file"],
        ),
        (lambda c: c["airfoils"]["wing_tip"].update(name="sd7037x"), ["airfoils.wing_tip.name", "'sd7037x'", "UIUC"]),
        (
            lambda c: c.update(aircraft="config/aircraft/no_such_plane.yaml"),
            ["config aircraft", "config/aircraft/no_such_plane.yaml", "no such file"],
        ),
        (lambda c: c.update(aircraft="config/aircraft"), ["config aircraft", "not a regular file"]),
    ],
)
def test_a_named_file_that_cannot_be_used_names_key_and_path(default_config: dict, edit, words) -> None:
    cfg = copy.deepcopy(default_config)
    edit(cfg)
    with pytest.raises(preflight.ConfigError) as err:
        preflight.check_named_files(cfg, SCHEMA, base_dir=REPO)
    for word in words:
        assert word in str(err.value)


def test_every_file_problem_is_reported_at_once(default_config: dict) -> None:
    cfg = copy.deepcopy(default_config)
    cfg["airfoils"]["wing_tip"]["name"] = "nope9999"
    cfg["airfoils"]["tail"]["name"] = "gone.dat"
    with pytest.raises(preflight.ConfigError) as err:
        preflight.check_named_files(cfg, SCHEMA, base_dir=REPO)
    assert "2 file(s)" in str(err.value)
    assert "airfoils.wing_tip.name" in str(err.value) and "airfoils.tail.name" in str(err.value)


def test_a_coordinate_file_that_exists_passes(default_config: dict, tmp_path: Path) -> None:
    (tmp_path / "tip.dat").write_text("tip\n1 0\n0 0\n1 0\n")
    cfg = copy.deepcopy(default_config)
    cfg["airfoils"]["wing_tip"]["name"] = "tip.dat"
    cfg["aircraft"] = str(REPO / cfg["aircraft"])  # an absolute path is used as it is
    preflight.check_named_files(cfg, SCHEMA, base_dir=tmp_path)


def test_airfoil_names_are_not_checked_without_aerosandbox(
    default_config: dict, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Where aerosandbox is not installed (``snakemake --lint`` with Snakemake alone) its database
    cannot be searched: a database name passes, a missing file is still an error."""
    monkeypatch.setattr(preflight, "_aerosandbox_airfoil_database", lambda: None)
    cfg = copy.deepcopy(default_config)
    cfg["airfoils"]["wing_tip"]["name"] = "sd7037x"
    preflight.check_named_files(cfg, SCHEMA, base_dir=REPO)
    cfg["airfoils"]["wing_tip"]["name"] = "missing/tip.dat"
    with pytest.raises(preflight.ConfigError, match="missing/tip.dat"):
        preflight.check_named_files(cfg, SCHEMA, base_dir=REPO)


@pytest.mark.parametrize(
    "name", ["sd7062", "mh45", "naca0009", "NACA2412", "e387", "naca23012", "sd7037x", "naca99999", "../sd7062"]
)
def test_known_airfoil_names_match_aerosandbox(name: str) -> None:
    """The independent reference: aerosandbox itself finds coordinates for the name, or not."""
    import warnings

    import aerosandbox as asb

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        has_coordinates = asb.Airfoil(name).coordinates is not None
    assert preflight.known_airfoil_name(name) is has_coordinates
    assert has_coordinates is (name in ("sd7062", "mh45", "naca0009", "NACA2412", "e387", "naca23012"))


@pytest.mark.parametrize(
    ("path", "value", "message"),
    [
        (("aero", "wingbody", "shards"), 4.0, "config aero.wingbody.shards: 4.0 is not of type 'integer'"),
        (("wing_study", "m"), 21.0, "config wing_study.m: 21.0 is not of type 'integer'"),
        (("seed",), True, "config seed: True is not of type 'integer'"),
        (("wing_study", "span_m"), True, "config wing_study.span_m: True is not of type 'number'"),
    ],
)
def test_strict_types(default_config: dict, path: tuple[str, ...], value: object, message: str) -> None:
    cfg = copy.deepcopy(default_config)
    node = cfg
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    with pytest.raises(preflight.ConfigError) as err:
        preflight.validate_strict(cfg, SCHEMA)
    assert message in str(err.value)


def test_snakemake_validate_alone_accepts_a_float_shard_count(default_config: dict) -> None:
    """Why the strict pass exists: JSON Schema counts 4.0 as an integer."""
    from snakemake.utils import validate

    cfg = copy.deepcopy(default_config)
    cfg["aero"]["wingbody"]["shards"] = 4.0
    validate(cfg, str(REPO / "workflow" / "schemas" / "config.schema.yaml"))  # no error


def test_every_type_error_is_reported_at_once(default_config: dict) -> None:
    cfg = copy.deepcopy(default_config)
    cfg["aero"]["wingbody"]["shards"] = 4.0
    cfg["aero"]["tail"]["shards"] = 2.0
    with pytest.raises(preflight.ConfigError) as err:
        preflight.validate_strict(cfg, SCHEMA)
    assert "2 invalid value(s)" in str(err.value)
    assert "aero.tail.shards" in str(err.value) and "aero.wingbody.shards" in str(err.value)


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("seed: 1\nwing_study:\n  m: 21\nseed: 2\n", ["cfg.yaml:4:", "duplicate key 'seed'", "line 1"]),
        ("wing_study:\n  m: 21\n  m: 31\n", ["cfg.yaml:3:", "duplicate key 'm'"]),
        ("seed: [1\nwing_study: {}\n", ["cfg.yaml:2:", "YAML syntax error"]),
    ],
)
def test_config_files_are_read_strictly(tmp_path: Path, text: str, words: list[str]) -> None:
    path = tmp_path / "cfg.yaml"
    path.write_text(text)
    assert yaml.safe_load(text.replace("[1\n", "[1]\n")) is not None  # PyYAML alone accepts duplicates
    with pytest.raises(preflight.ConfigError) as err:
        preflight.check_config_files([path])
    for word in words:
        assert word in str(err.value)


def test_missing_config_files_are_left_to_snakemake(tmp_path: Path) -> None:
    preflight.check_config_files([tmp_path / "absent.yaml"])  # Snakemake's own message covers it


def test_a_config_file_that_is_not_utf8_names_its_line(tmp_path: Path) -> None:
    path = tmp_path / "cfg.yaml"
    path.write_bytes(b"seed: 1\nwing_study:  # \xe9t\xe9\n  m: 21\n")
    with pytest.raises(preflight.ConfigError) as err:
        preflight.check_config_files([path])
    assert "cfg.yaml:2: not UTF-8 text: byte 0xe9 at column 16" in str(err.value)
