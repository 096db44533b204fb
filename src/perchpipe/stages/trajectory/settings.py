"""The ``trajectories`` config section as typed, frozen settings, built once at the stage boundary.

:meth:`TrajectorySettings.from_config` reads one case's slice (:func:`~perchpipe.stages.trajectory.cases.case_settings`)
of a config the workflow has validated with the schema's defaults set
(``workflow/schemas/config.schema.yaml``): every key is present, so no default is repeated here,
and the solvers never see the raw mapping. Standard library only.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from perchpipe.aero.stall import StallModel


@dataclass(frozen=True)
class Intervals:
    """Collocation intervals per phase (``n_intervals``)."""

    point_mass: int
    climb: int
    dive: int


@dataclass(frozen=True)
class MeshRefinement:
    """``mesh_refinement``: per-interval defect tolerance (flight states, mixing states), passes, cap."""

    tolerance: tuple[float, float]
    max_passes: int
    max_intervals: int


@dataclass(frozen=True)
class StallSettings:
    """``stall``: the separated-flow model of (3.10)–(3.15) (time constants in chords)."""

    flat_plate: str
    p0_form: str
    tau1_chords: float
    tau2_chords: float

    @classmethod
    def from_config(cls, st: Mapping[str, Any]) -> StallSettings:
        """The settings of a validated ``trajectories.stall`` mapping (every key present)."""
        return cls(
            flat_plate=str(st["flat_plate"]),
            p0_form=str(st["p0_form"]),
            tau1_chords=float(st["tau1_chords"]),
            tau2_chords=float(st["tau2_chords"]),
        )

    def model(self) -> StallModel:
        """The separated-flow model of (3.10)–(3.15) these settings describe (its other parameters at
        their defaults)."""
        from perchpipe.aero.stall import StallModel  # imported here: this module is standard library only

        return StallModel(
            flat_plate=self.flat_plate, p0_form=self.p0_form, tau1_chords=self.tau1_chords, tau2_chords=self.tau2_chords
        )


@dataclass(frozen=True)
class PointMassSettings:
    """``point_mass``, without its sweep lists: the start-speed scan and the starts per speed."""

    start_speeds: tuple[float, ...]
    n_starts: int


@dataclass(frozen=True)
class AircraftSettings:
    """``aircraft``, without its sweep lists: the c.g. margins (c̄ ahead of the neutral point) of the
    slice's c.g. positions, and whether the actuator ranges stay within the database's axes."""

    cg_static_margin: tuple[tuple[str, float], ...]
    actuators_within_database: bool

    def static_margin(self, cg: str) -> float:
        """The static margin of c.g. position ``cg``."""
        return dict(self.cg_static_margin)[cg]


@dataclass(frozen=True)
class TrajectorySettings:
    """How one trajectory case is solved (the ``trajectories`` section, typed).

    ``point_mass`` and ``aircraft`` are None when the slice has no such section (a case's slice
    holds only its own kind's)."""

    V0_bounds: tuple[float, float]
    n_intervals: Intervals
    control_smoothing: float
    mixing_transcription: str
    method: str
    dive_weight: float
    joint_max_iter: int
    dive_priority: str
    lexicographic_tolerance: float
    cold_path: str
    dive_start: str
    dive_max_time: float
    dive_grading: float
    mesh_refinement: MeshRefinement
    stall: StallSettings
    point_mass: PointMassSettings | None
    aircraft: AircraftSettings | None

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any]) -> TrajectorySettings:
        """The settings of a validated ``trajectories`` mapping (or one case's slice of it)."""
        n, mr, st = cfg["n_intervals"], cfg["mesh_refinement"], cfg["stall"]
        pm, ac = cfg.get("point_mass"), cfg.get("aircraft")  # a case's slice keeps one of the two
        lo, hi = cfg["V0_bounds"]
        return cls(
            V0_bounds=(float(lo), float(hi)),
            n_intervals=Intervals(int(n["point_mass"]), int(n["climb"]), int(n["dive"])),
            control_smoothing=float(cfg["control_smoothing"]),
            mixing_transcription=str(cfg["mixing_transcription"]),
            method=str(cfg["method"]),
            dive_weight=float(cfg["dive_weight"]),
            joint_max_iter=int(cfg["joint_max_iter"]),
            dive_priority=str(cfg["dive_priority"]),
            lexicographic_tolerance=float(cfg["lexicographic_tolerance"]),
            cold_path=str(cfg["cold_path"]),
            dive_start=str(cfg["dive_start"]),
            dive_max_time=float(cfg["dive_max_time"]),
            dive_grading=float(cfg["dive_grading"]),
            mesh_refinement=MeshRefinement(
                tolerance=(float(mr["tolerance"][0]), float(mr["tolerance"][1])),
                max_passes=int(mr["max_passes"]),
                max_intervals=int(mr["max_intervals"]),
            ),
            stall=StallSettings.from_config(st),
            point_mass=None
            if pm is None
            else PointMassSettings(tuple(float(v) for v in pm["start_speeds"]), int(pm["n_starts"])),
            aircraft=None
            if ac is None
            else AircraftSettings(
                cg_static_margin=tuple((str(k), float(v)) for k, v in ac["cg_static_margin"].items()),
                actuators_within_database=bool(ac["actuators_within_database"]),
            ),
        )
