"""Tests of perchpipe.tools.io: Parquet artifacts with provenance, atomic writes, canonical config."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import perchpipe
from perchpipe.stages.aero import read_database
from perchpipe.tools import io as pio


def _frame() -> pd.DataFrame:
    return pd.DataFrame(
        {
            "a": [0.0, 0.1, 0.2],
            "L_N": [0.0645, 0.05, 0.04],
            "label": ["x", "y", "z"],
            "n": np.array([1, 2, 3], dtype=np.int64),
        }
    )


# ---------------------------------------------------------------------------- round trip


def test_round_trip_with_metadata(tmp_path: Path) -> None:
    df = _frame()
    out = tmp_path / "deep" / "dir" / "table.parquet"  # parent directories are created
    cfg = {"span_m": 2, "table_a": [0, 0.1], "nested": {"z": 1, "a": True}}
    pio.write_parquet(
        df,
        out,
        artifact="wing_study/table_1_1",
        config_slice=cfg,
        schema_version=3,
        extra={"status": "ok", "iterations": np.int64(7)},
    )
    back, meta = pio.read_parquet(out)
    pd.testing.assert_frame_equal(back, df, check_dtype=False)
    assert list(back.columns) == list(df.columns)
    assert meta["artifact"] == "wing_study/table_1_1"
    assert meta["schema_version"] == 3
    assert meta["perchpipe_version"] == perchpipe.__version__
    assert meta["config"] == pio.canonical(cfg)
    assert meta["config"] == {"nested": {"a": True, "z": 1.0}, "span_m": 2.0, "table_a": [0.0, 0.1]}
    assert meta["extra"] == {"iterations": 7, "status": "ok"}
    # plain pandas opens it too
    pd.testing.assert_frame_equal(pd.read_parquet(out), df, check_dtype=False)
    # no temporary file left beside it
    assert sorted(p.name for p in out.parent.iterdir()) == ["table.parquet"]


def test_default_schema_version_and_extra(tmp_path: Path) -> None:
    out = tmp_path / "t.parquet"
    pio.write_parquet(_frame(), out, artifact="t", config_slice={})
    _, meta = pio.read_parquet(out)
    assert meta["schema_version"] == 1
    assert meta["extra"] == {}
    assert meta["config"] == {}


def test_written_file_has_normal_permissions(tmp_path: Path) -> None:
    out = tmp_path / "t.parquet"
    pio.write_parquet(_frame(), out, artifact="t", config_slice={})
    umask = os.umask(0)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~umask


def test_read_rejects_foreign_parquet(tmp_path: Path) -> None:
    out = tmp_path / "plain.parquet"
    _frame().to_parquet(out)
    with pytest.raises(ValueError, match="plain.parquet.*not a perchpipe artifact"):
        pio.read_parquet(out)


def test_read_rejects_non_parquet(tmp_path: Path) -> None:
    out = tmp_path / "junk.parquet"
    out.write_text("this is not parquet")
    with pytest.raises(ValueError, match="junk.parquet"):
        pio.read_parquet(out)


def test_read_missing_file(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="missing.parquet"):
        pio.read_parquet(tmp_path / "missing.parquet")


def test_read_checks_the_artifact_kind(tmp_path: Path) -> None:
    out = tmp_path / "tail.parquet"
    pio.write_parquet(_frame(), out, artifact="aero/tail", config_slice={})
    with pytest.raises(pio.ArtifactKindError) as info:
        pio.read_parquet(out, expected="polars/airfoil")
    assert str(info.value) == (
        f"{out}: expected a polars/airfoil artifact, found aero/tail (a file of the wrong kind was given as this input)"
    )
    assert isinstance(info.value, ValueError)
    assert (info.value.path, info.value.expected, info.value.found) == (str(out), ("polars/airfoil",), "aero/tail")
    with pytest.raises(
        pio.ArtifactKindError, match="expected a trim/sweep or trim/maneuvers artifact, found aero/tail"
    ):
        pio.read_parquet(out, expected=("trim/sweep", "trim/maneuvers"))
    with pytest.raises(pio.ArtifactKindError, match="expected an aero/tail_shard artifact"):
        pio.read_parquet(out, expected="aero/tail_shard")  # a sub-kind is not its parent
    with pytest.raises(pio.ArtifactKindError):
        pio.read_parquet(out, expected="aero/tai")  # a kind is matched whole, not as a text prefix
    for ok in (None, "aero/tail", ("polars/airfoil", "aero/tail"), "aero", ["aero"]):
        frame, meta = pio.read_parquet(out, expected=ok)
        assert meta["artifact"] == "aero/tail" and len(frame) == 3
    for bad in ("", (), ("aero/tail", 3)):
        with pytest.raises(TypeError, match="expected must be"):
            pio.read_parquet(out, expected=bad)


# ---------------------------------------------------------------------------- stage inputs of the wrong kind


def _polar_artifact(path: Path) -> str:
    """A section polar artifact (kind polars/airfoil), as rule airfoil_polars writes it."""
    from test_aerotable import thin_airfoil_polar

    pio.write_parquet(thin_airfoil_polar("x", -2.0).to_frame(), path, artifact="polars/airfoil", config_slice={})
    return str(path)


@pytest.fixture(scope="module")
def stage_files(synthetic_database, tmp_path_factory) -> dict[str, str]:
    """A polar artifact, the aero tables, and every reproduction input pointing at the polar."""
    from perchpipe.stages import reproduction

    root = tmp_path_factory.mktemp("kinds")
    database, _ = synthetic_database
    files = {
        "polar": _polar_artifact(root / "polar.parquet"),
        "wingbody": str(root / "wingbody.parquet"),
        "tail": str(root / "tail.parquet"),
    }
    pio.write_parquet(database.wingbody, files["wingbody"], artifact="aero/wingbody", config_slice={})
    pio.write_parquet(database.tail, files["tail"], artifact="aero/tail", config_slice={})
    return (
        files
        | {"root": str(root), "repo": str(Path(perchpipe.__file__).resolve().parents[2])}
        | {f"reproduction:{k}": files["polar"] for k in reproduction.ARTIFACTS}
    )


def _stability(f: dict[str, str], **inputs: str) -> None:
    from test_aerotable import ARES

    from perchpipe.stages import stability

    files = {"wingbody": f["wingbody"], "tail": f["tail"], "sweep": f["polar"], "maneuvers": f["polar"], **inputs}
    stability.run(
        cfg={}, aircraft=ARES, **files, outputs={k: f"{f['root']}/{k}.parquet" for k in ("eigenvalues", "plants")}
    )


def _simulate(f: dict[str, str]) -> None:
    from test_aerotable import ARES

    from perchpipe.stages import simulate

    simulate.run(
        cfg={},
        aircraft=ARES,
        wingbody=f["wingbody"],
        tail=f["tail"],
        maneuvers=f["polar"],
        output=f"{f['root']}/sim.parquet",
        case="pitch_up",
    )


def _reproduction(f: dict[str, str]) -> None:
    from perchpipe.stages import reproduction

    paths = {k: v for k, v in ((k.partition(":")[2], v) for k, v in f.items()) if k}
    refs = {k: str(Path(f["repo"]) / p) for k, p in reproduction.REFERENCES.items()}
    reproduction.Inputs(paths | refs).artifact("tail")


def _plots(call: str, f: dict[str, str]) -> None:
    from perchpipe.stages import figures as plots

    out = f"{f['root']}/fig.png"
    {
        "trim": lambda: plots.render_trim_figure(name="fig_2_9_trim_sweep", inputs={"sweep": f["polar"]}, output=out),
        "aero": lambda: plots.render_aero_figure(
            name=next(iter(plots.AERO_FIGURES)), inputs={"tail": f["polar"]}, aircraft={}, output=out
        ),
        "stability": lambda: plots.render_stability_figure(
            name="fig_2_10_eigenvalues_alpha", inputs={"eigenvalues": f["polar"]}, output=out
        ),
        "wing": lambda: plots.render_wing_figure(
            name=next(iter(plots.WING_FIGURES)), inputs={"table_1_1": f["polar"]}, output=out
        ),
    }[call]()


def _aerotable(call: str, f: dict[str, str]) -> None:
    from perchpipe.stages import aero as aerotable

    {
        "polars": lambda: aerotable._load_polars({"wing_root": f["tail"]}),
        "gather": lambda: aerotable.gather(
            component="tail", inputs=[f["polar"]], cfg={}, geometry={}, output=f"{f['root']}/g.parquet"
        ),
        "database": lambda: read_database(f["polar"], f["tail"]),
    }[call]()


def _trajectory_summary(f: dict[str, str]) -> None:
    from perchpipe.stages.trajectory import summary as tr_summary

    tr_summary.summary(inputs=[f["polar"]], cfg={}, output=f"{f['root']}/summary.parquet")


# (loader, expected kind, found kind); the polar file stands for "a file of the wrong kind"
WRONG_KIND_LOADERS = [
    pytest.param(lambda f: _stability(f), "trim/sweep", "polars/airfoil", id="stability-sweep (was KeyError 'status')"),
    pytest.param(
        lambda f: _stability(f, sweep=f["tail"], maneuvers=f["tail"]),
        "trim/sweep",
        "aero/tail",
        id="stability-sweep-aero",
    ),
    pytest.param(lambda f: _stability(f, wingbody=f["tail"]), "aero/wingbody", "aero/tail", id="stability-wingbody"),
    pytest.param(_simulate, "trim/maneuvers", "polars/airfoil", id="simulate-maneuvers"),
    pytest.param(lambda f: _aerotable("polars", f), "polars", "aero/tail", id="aero-shard-polars"),
    pytest.param(lambda f: _aerotable("gather", f), "aero/tail_shard", "polars/airfoil", id="aero-gather"),
    pytest.param(lambda f: _aerotable("database", f), "aero/wingbody", "polars/airfoil", id="aero-database"),
    pytest.param(_trajectory_summary, "trajectories/case", "polars/airfoil", id="trajectory-summary"),
    pytest.param(_reproduction, "aero/tail", "polars/airfoil", id="reproduction-input"),
    pytest.param(lambda f: _plots("trim", f), "trim/sweep", "polars/airfoil", id="figure-trim (was KeyError 'status')"),
    pytest.param(lambda f: _plots("aero", f), "aero/tail", "polars/airfoil", id="figure-aero"),
    pytest.param(lambda f: _plots("stability", f), "stability/eigenvalues", "polars/airfoil", id="figure-stability"),
    pytest.param(lambda f: _plots("wing", f), "wing_study/table_1_1", "polars/airfoil", id="figure-wing-study"),
]


@pytest.mark.parametrize(("loader", "expected", "found"), WRONG_KIND_LOADERS)
def test_stage_loaders_refuse_a_wrong_kind(stage_files: dict[str, str], loader, expected: str, found: str) -> None:
    with pytest.raises(pio.ArtifactKindError) as info:
        loader(stage_files)
    message = str(info.value)
    assert f"expected a {expected} artifact" in message or f"expected an {expected} artifact" in message, message
    assert f"found {found} (a file of the wrong kind was given as this input)" in message, message


def test_cli_polar_option_refuses_a_wrong_kind_and_show_takes_any(stage_files: dict[str, str]) -> None:
    from perchpipe.tools.cli import common as cli

    with pytest.raises(cli.UsageError, match="expected a polars artifact, found aero/tail"):
        cli._read_polar(stage_files["tail"])
    for key in ("polar", "tail"):
        assert cli._read_artifact(stage_files[key])[2]["artifact"] in ("polars/airfoil", "aero/tail")


def test_write_rejects_bad_arguments(tmp_path: Path) -> None:
    with pytest.raises(TypeError):
        pio.write_parquet([1, 2], tmp_path / "x.parquet", artifact="x", config_slice={})  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        pio.write_parquet(_frame(), tmp_path / "x.parquet", artifact="", config_slice={})
    with pytest.raises(TypeError):
        pio.write_parquet(_frame(), tmp_path / "x.parquet", artifact="x", config_slice={"f": object()})
    assert not any(tmp_path.iterdir())


# ---------------------------------------------------------------------------- atomicity


def test_failed_write_leaves_old_file_and_no_temp(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import pyarrow.parquet as pq

    out = tmp_path / "t.parquet"
    pio.write_parquet(_frame(), out, artifact="old", config_slice={"v": 1})
    before = out.read_bytes()

    real_write_table = pq.write_table

    def exploding_write_table(table, where, *args, **kwargs):
        real_write_table(table.slice(0, 1), where, *args, **kwargs)  # something lands on disk...
        raise RuntimeError("disk on fire")  # ...then the write fails mid-way

    monkeypatch.setattr(pq, "write_table", exploding_write_table)
    with pytest.raises(RuntimeError, match="disk on fire"):
        pio.write_parquet(_frame(), out, artifact="new", config_slice={"v": 2})

    assert out.read_bytes() == before
    assert pio.read_parquet(out)[1]["artifact"] == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.parquet"]


def test_failed_first_write_leaves_nothing(tmp_path: Path) -> None:
    out = tmp_path / "sub" / "fig.png"
    with pytest.raises(KeyError):
        with pio.atomic_path(out) as tmp:
            tmp.write_bytes(b"partial")
            raise KeyError("boom")
    assert not out.exists()
    assert list(out.parent.iterdir()) == []


def test_atomic_path_success(tmp_path: Path) -> None:
    out = tmp_path / "fig.png"
    out.write_bytes(b"old")
    with pio.atomic_path(out) as tmp:
        assert tmp.parent == out.parent
        assert tmp.suffix == ".png"
        assert tmp != out
        assert out.read_bytes() == b"old"  # untouched until the body succeeds
        tmp.write_bytes(b"new")
    assert out.read_bytes() == b"new"
    assert [p.name for p in tmp_path.iterdir()] == ["fig.png"]


def test_atomic_path_with_matplotlib(tmp_path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    out = tmp_path / "figures" / "fig.png"
    with pio.atomic_path(out) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in out.parent.iterdir()] == ["fig.png"]


def test_atomic_path_body_that_writes_nothing_fails(tmp_path: Path) -> None:
    out = tmp_path / "x.bin"
    with pytest.raises(FileNotFoundError):
        with pio.atomic_path(out) as tmp:
            tmp.unlink()
    assert not out.exists()


# ---------------------------------------------------------------------------- canonical form


def test_canonical_numbers_are_type_stable() -> None:
    assert pio.canonical({"m": 1}) == pio.canonical({"m": 1.0})
    assert pio.canonical_json({"m": 1}) == pio.canonical_json({"m": 1.0})
    assert pio.canonical(np.int64(3)) == 3.0 and isinstance(pio.canonical(np.int64(3)), float)
    assert pio.canonical(np.float32(0.5)) == 0.5
    assert pio.canonical([1, 2.5, (3,)]) == [1.0, 2.5, [3.0]]


def test_canonical_keeps_bools_strings_none() -> None:
    assert pio.canonical(True) is True
    assert pio.canonical(np.bool_(False)) is False
    assert pio.canonical({"a": None, "b": "x"}) == {"a": None, "b": "x"}
    assert pio.canonical_json({"t": True}) != pio.canonical_json({"t": 1})


def test_canonical_sorts_keys_recursively() -> None:
    a = {"b": {"y": 1, "x": [{"q": 2, "p": 1}]}, "a": 0}
    b = {"a": 0.0, "b": {"x": [{"p": 1.0, "q": 2.0}], "y": 1.0}}
    assert pio.canonical(a) == pio.canonical(b)
    assert list(pio.canonical(a)) == ["a", "b"]
    assert list(pio.canonical(a)["b"]) == ["x", "y"]
    assert pio.canonical_json(a) == pio.canonical_json(b)
    assert pio.canonical_json(a) == '{"a":0.0,"b":{"x":[{"p":1.0,"q":2.0}],"y":1.0}}'
    # repr (what Snakemake stores for params) is stable too
    assert repr(pio.canonical(a)) == repr(pio.canonical(b))


def test_canonical_distinguishes_real_changes() -> None:
    assert pio.canonical({"m": 21}) != pio.canonical({"m": 22})
    assert pio.canonical([0.0, 0.1]) != pio.canonical([0.1, 0.0])


def test_canonical_rejects_non_data() -> None:
    with pytest.raises(TypeError, match="cfg|config"):
        pio.canonical({"x": object()})
    with pytest.raises(TypeError):
        pio.canonical({1: "a"})
    with pytest.raises(ValueError):
        pio.canonical({"x": float("nan")})
    json.loads(pio.canonical_json({"x": [1, {"y": None}]}))


def test_progress_lines_carry_rate_and_eta() -> None:
    """A fake clock: 10 cases in 5 s is 2 cases/s, so 30 more take 15 s; lines are throttled
    to one per ``every_s`` but the last update always logs."""
    import logging

    from perchpipe.tools.io import Progress

    records: list[str] = []

    class Collect(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            records.append(record.getMessage())

    logger = logging.getLogger("perchpipe.test_progress")
    logger.addHandler(Collect())
    logger.setLevel(logging.INFO)
    now = [0.0]
    p = Progress(logger, "tail cases", 40, every_s=10.0, clock=lambda: now[0])
    now[0] = 5.0
    p.update(10)
    assert records == ["tail cases: 10/40 cases (25 %), 2 cases/s, elapsed 5.0 s, ETA 15.0 s"]
    now[0] = 6.0
    p.update(2)  # within every_s of the last line: silent
    assert len(records) == 1
    now[0] = 200.0
    p.update(28)
    assert records[-1] == "tail cases: 40/40 cases (100 %), 0.2 cases/s, elapsed 3 min 20 s, ETA 0.0 s"
