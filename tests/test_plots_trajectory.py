"""Chapter 3 figures (Figs 3.8-3.23) from synthetic trajectory artifacts.

The cases are those of :func:`perchpipe.stages.trajectory.cases` for a small config; their time
histories are made-up smooth dives and climbs that end at the perch (0, 0), written with
:func:`perchpipe.tools.io.write_parquet` in the format of :func:`perchpipe.stages.trajectory.run_case`.
"""

from __future__ import annotations

import functools
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pandas as pd
import pytest

from perchpipe.flight.point_mass import point_mass_aero
from perchpipe.ocp import point_mass
from perchpipe.ocp.settings import SolverSettings, TranscriptionSettings
from perchpipe.report.figures import ch3, names, style
from perchpipe.stages import figures
from perchpipe.stages.trajectory import cases as tr_cases
from perchpipe.stages.trajectory import solve as tr_solve
from perchpipe.stages.trajectory import summary as tr_summary
from perchpipe.tools.io import write_parquet

CFG = {
    "baseline": {"thrust_to_weight": 0.1, "alpha_max_deg": 60.0, "final_speed": 0.1},
    "point_mass": {
        "alpha_max_deg": [20.0, 45.0, 60.0],
        "thrust_to_weight": [0.0, 0.1, 0.25],
        "final_speed": [0.1, 0.3],
    },
    "aircraft": {
        "configurations": ["conventional", "morphing"],
        "cg": ["stable", "neutral", "unstable"],
        "cg_static_margin": {"stable": 0.1, "neutral": 0.0, "unstable": -0.05},
        "thrust_to_weight": [0.05, 0.1, 0.25],
    },
    "V0_bounds": [0.3, 3.0],
}
FAILED = {"point_mass_T0p25_a60_vf0p1", "conventional_T0p1_a60_vf0p1_unstable", "morphing_T0p05_a60_vf0p1_neutral"}
SUMMARY_COLUMNS = tr_summary.SUMMARY_COLUMNS
EXPECTED_FIGURES = [
    "fig_3_3_conventional_alpha_max",
    "fig_3_8_point_mass_start_speed",
    "fig_3_9_point_mass_alpha_max",
    "fig_3_10_point_mass_alpha_max_histories",
    "fig_3_11_point_mass_thrust",
    "fig_3_12_point_mass_thrust_histories",
    "fig_3_13_point_mass_full",
    "fig_3_14_conventional_thrust",
    "fig_3_15_conventional_full",
    "fig_3_16_conventional_cg",
    "fig_3_17_conventional_cg_histories",
    "fig_3_18_morphing_cg",
    "fig_3_19_morphing_climb_histories",
    "fig_3_20_morphing_full",
    "fig_3_21_morphing_dive_histories",
    "fig_3_22_fixed_vs_morphing",
    "fig_3_23_elevator_authority",
]


@functools.cache
def start_speed_family() -> list[dict]:
    """Fig. 3.8 metadata from a real (coarse) point-mass optimum: the open-loop re-runs."""
    problem = point_mass.ClimbProblem(V0=2.2, Vf=0.1, thrust_max=0.1, aero=point_mass_aero())
    scan_settings = (TranscriptionSettings(n_climb=20), SolverSettings(n_starts=3))
    climb = point_mass.climb_collocation(problem, *scan_settings)
    assert climb.success, climb.status
    return tr_solve.start_speed_family(problem, climb)


def case_frame(c: tr_cases.Case, k: int) -> pd.DataFrame:
    """A dive from altitude down to (x_c, h_c) then a climb to the perch at the origin."""
    n = 21
    s = np.linspace(0.0, 1.0, n)
    depth, length = 0.4 + 0.1 * k, 2.0 + 0.2 * k
    climb = {"x": -length * (1.0 - s), "h": -depth * (1.0 - s) ** 2, "t": 1.5 + 2.0 * s}
    dive = {"x": -length - 3.0 * (1.0 - s), "h": -depth + 1.5 * np.cos(0.5 * np.pi * s), "t": 1.5 * s}
    parts = []
    for phase, p in (("dive", dive), ("climb", climb)):
        gamma = np.arctan2(np.gradient(p["h"]), np.gradient(p["x"]))
        alpha = np.radians(5.0 + (c.alpha_max_deg - 5.0) * s) if phase == "climb" else np.radians(3.0 + 0 * s)
        frame = pd.DataFrame(
            {
                "phase": phase,
                "t": p["t"],
                "V": 2.0 - 1.5 * s,
                "gamma_rad": gamma,
                "x": p["x"],
                "h": p["h"],
                "alpha_rad": alpha,
                "theta_rad": alpha + gamma,
                "thrust_to_weight": c.thrust_to_weight * s,
            }
        )
        if c.kind != "point_mass":
            frame = frame.assign(
                q=np.gradient(alpha + gamma),
                p_body=0.2 * s,
                p_wing=0.3 * s,
                p_tail=0.1 * s,
                incidence_rad=np.radians(-5.0 * s),
                boom_rad=np.radians(45.0 - 30.0 * s),
                tail_incidence_rad=np.radians(10.0 * s),
                elevator_rad=np.radians(-10.0 * s + 2.0 * k),
                dCM_up=-0.2 + 0.05 * s,
                dCM_down=0.15 - 0.03 * s - 0.01 * k,
                CM=0.0 * s,
            )
        parts.append(frame)
    frame = pd.concat(parts, ignore_index=True)
    return frame.assign(t_s=frame["t"] * 0.3, V_mps=frame["V"] * 3.0, x_m=frame["x"] * 0.9, h_m=frame["h"] * 0.9)


def write_study(root: Path, kinds: tuple[str, ...] = tr_cases.KINDS) -> tuple[str, list[str]]:
    """Case files and summary of the cases of ``kinds``; returns (summary path, case paths)."""
    rows, paths = [], []
    for k, c in enumerate(tr_cases.cases(CFG).values()):
        if c.kind not in kinds:
            continue
        ok = c.name not in FAILED
        record = {
            **c.__dict__,
            "undershoot": -0.1 * k,
            "undershoot_m": -0.09 * k,
            "dive_altitude": 1.5,
            "start_speed": 2.0,
            "climb_time": 2.0,
            "dive_time": 1.5,
            "status": "Solve_Succeeded" if ok else "Infeasible_Problem_Detected",
            "success": ok,
            "dive_status": "Solve_Succeeded",
            "dive_success": True,
            "iterations": 40,
            "wall_time_s": 1.0,
            "dive_wall_time_s": 0.5,
            "constraint_violation": 1e-9,
            "resimulation_defect": 1e-4,
        }
        path = root / "trajectories" / f"{c.name}.parquet"
        write_parquet(
            case_frame(c, k),
            path,
            artifact="trajectories/case",
            config_slice={"trajectories": CFG, "case": c.__dict__},
            extra={
                "record": record,
                **({"start_speed_family": start_speed_family()} if c.kind == "point_mass" else {}),
            },
        )
        rows.append({key: record.get(key) for key in SUMMARY_COLUMNS})
        paths.append(str(path))
    summary = root / "trajectories" / "summary.parquet"
    write_parquet(
        pd.DataFrame(rows, columns=list(SUMMARY_COLUMNS)),
        summary,
        artifact="trajectories/summary",
        config_slice={"trajectories": CFG},
    )
    return str(summary), paths


@pytest.fixture(scope="module")
def study(tmp_path_factory) -> tuple[str, list[str]]:
    return write_study(tmp_path_factory.mktemp("study"))


def assert_png(path: Path) -> None:
    assert path.is_file(), path
    assert path.stat().st_size > 5_000, f"{path.name}: only {path.stat().st_size} bytes"
    image = mpimg.imread(path)
    assert (image != image[0, 0]).any(), f"{path.name} has a single colour"


def test_figure_names():
    assert names.TRAJECTORY_FIGURES == EXPECTED_FIGURES


@pytest.mark.parametrize("fig", EXPECTED_FIGURES)
def test_every_figure_renders(study, tmp_path, fig):
    summary, cases = study
    out = tmp_path / "figures" / f"{fig}.png"
    figures.trajectory_figure(fig, summary=summary, cases=cases, output=str(out))
    assert_png(out)
    assert [p.name for p in out.parent.iterdir()] == [out.name]  # atomic: no temporary file left


def test_sweeps_select_about_the_baseline(study):
    """A case is in every sweep it belongs to, whatever its summary group."""
    data = figures.TrajectoryArtifacts(*study)

    def names(cases: list[ch3.TrajectoryCase]) -> list[str]:
        return [row["name"] for row, _ in cases]

    thrust = names(data.select("point_mass", "thrust"))
    assert thrust == ["point_mass_T0_a60_vf0p1", "point_mass_T0p1_a60_vf0p1", "point_mass_T0p25_a60_vf0p1"]
    assert data.summary.set_index("name").loc["point_mass_T0p1_a60_vf0p1", "group"] == "alpha_max"
    assert [r["alpha_max_deg"] for r, _ in data.select("point_mass", "alpha_max")] == [20.0, 45.0, 60.0]
    assert [r["cg"] for r, _ in data.select("conventional", "cg")] == ["stable", "neutral", "unstable"]
    assert [r["thrust_to_weight"] for r, _ in data.select("morphing", "thrust")] == [0.05, 0.1, 0.25]
    assert names(data.select(("conventional", "morphing"), "baseline")) == [
        "conventional_T0p1_a60_vf0p1_neutral",
        "morphing_T0p1_a60_vf0p1_neutral",
    ]


def test_unsolved_cases_are_labelled():
    row = pd.Series(
        {
            "name": "x",
            "kind": "morphing",
            "thrust_to_weight": 0.05,
            "success": False,
            "status": "Infeasible_Problem_Detected",
        }
    )
    style = ch3._case_style(0, row, "thrust")
    assert style["label"] == "T/W_max = 0.05 (not solved: Infeasible_Problem_Detected)"
    assert style["ls"] == "--"


def test_unknown_figure_raises(study, tmp_path):
    summary, cases = study
    with pytest.raises(ValueError, match="fig_3_99_nothing"):
        figures.trajectory_figure("fig_3_99_nothing", summary=summary, cases=cases, output=str(tmp_path / "x.png"))
    assert not (tmp_path / "x.png").exists()


@pytest.mark.parametrize(
    "fig", ["fig_3_16_conventional_cg", "fig_3_19_morphing_climb_histories", "fig_3_23_elevator_authority"]
)
def test_empty_selection_still_writes_a_figure(tmp_path, fig):
    summary, cases = write_study(tmp_path / "reduced", kinds=("point_mass",))
    out = tmp_path / f"{fig}.png"
    figures.trajectory_figure(fig, summary=summary, cases=cases, output=str(out))
    assert out.is_file() and out.stat().st_size > 1_000


def test_fig_3_8_family_and_figure(tmp_path):
    family = start_speed_family()
    assert [r["factor"] for r in family] == list(tr_solve.FIG_3_8_FACTORS)
    for r in family:
        assert len(r["t"]) == len(r["x"]) == len(r["h"]) == len(r["V"])
        assert r["V"][0] == pytest.approx(r["V0"])
        assert r["end"] in {"V=0", "time cap"}
    fig = ch3.fig_3_8(family, "Fig. 3.8 test")
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any(label.startswith("V0 = V* =") for label in labels) and "perch" in labels
    out = tmp_path / "fig_3_8.png"
    style.save_figure(fig, out)
    assert_png(out)


def test_fig_3_8_needs_the_family_metadata(tmp_path):
    summary, cases = write_study(tmp_path / "old")
    base = next(p for p in cases if Path(p).stem == "point_mass_T0p1_a60_vf0p1")
    frame, meta = __import__("perchpipe.tools.io").tools.io.read_parquet(base)
    write_parquet(
        frame,
        base,
        artifact="trajectories/case",
        config_slice=meta["config"],
        extra={"record": meta["extra"]["record"]},
    )
    with pytest.raises(ValueError, match="no start_speed_family"):
        figures.trajectory_figure(
            "fig_3_8_point_mass_start_speed", summary=summary, cases=cases, output=str(tmp_path / "f.png")
        )
