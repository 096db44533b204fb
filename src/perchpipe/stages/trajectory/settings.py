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
class SearchClass:
    """``search.point_mass`` or ``search.aircraft``: the global search of one class of cases (see
    :class:`perchpipe.ocp.search.SearchSettings`, which :meth:`TrajectorySettings.search_settings` builds)."""

    starts: int
    batches: int
    refine: int
    hops: int
    patience: int
    hop_scale: float
    coarse_max_iter: int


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

    ``aircraft`` is None when the slice has no such section (a case's slice holds only its own kind's)."""

    V0_bounds: tuple[float, float]
    n_intervals: Intervals
    coarse_intervals: Intervals
    control_smoothing: float
    point_mass_control_smoothing: float
    mixing_transcription: str
    dive_weight: float
    joint_max_iter: int
    dive_priority: str
    lexicographic_tolerance: float
    dive_start: str
    dive_max_time: float
    dive_grading: float
    mesh_refinement: MeshRefinement
    stall: StallSettings
    search: dict[str, SearchClass]
    search_seed: int
    search_tolerance: float
    aircraft: AircraftSettings | None

    def search_settings(self, kind: str, case_name: str) -> Any:
        """The :class:`perchpipe.ocp.search.SearchSettings` of a case of ``kind``: its class's
        budget, the tolerance, and a seed of its own (the config's seed and the case's name, so
        that cases do not share their design points)."""
        import zlib

        from perchpipe.ocp.search import SearchSettings

        k = self.search["point_mass" if kind == "point_mass" else "aircraft"]
        return SearchSettings(
            starts=k.starts,
            batches=k.batches,
            refine=k.refine,
            hops=k.hops,
            patience=k.patience,
            hop_scale=k.hop_scale,
            tolerance=self.search_tolerance,
            seed=int(self.search_seed) * 100_003 + zlib.crc32(case_name.encode()) % 100_003,
        )

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any]) -> TrajectorySettings:
        """The settings of a validated ``trajectories`` mapping (or one case's slice of it)."""
        n, nc, mr, st, se = (
            cfg["n_intervals"],
            cfg["coarse_intervals"],
            cfg["mesh_refinement"],
            cfg["stall"],
            cfg["search"],
        )
        ac = cfg.get("aircraft")  # a case's slice keeps its own kind's section only
        lo, hi = cfg["V0_bounds"]
        cs = cfg["control_smoothing"]
        return cls(
            V0_bounds=(float(lo), float(hi)),
            n_intervals=Intervals(int(n["point_mass"]), int(n["climb"]), int(n["dive"])),
            coarse_intervals=Intervals(int(nc["point_mass"]), int(nc["climb"]), int(nc["dive"])),
            control_smoothing=float(cs["aircraft"]),
            point_mass_control_smoothing=float(cs["point_mass"]),
            mixing_transcription=str(cfg["mixing_transcription"]),
            dive_weight=float(cfg["dive_weight"]),
            joint_max_iter=int(cfg["joint_max_iter"]),
            dive_priority=str(cfg["dive_priority"]),
            lexicographic_tolerance=float(cfg["lexicographic_tolerance"]),
            dive_start=str(cfg["dive_start"]),
            dive_max_time=float(cfg["dive_max_time"]),
            dive_grading=float(cfg["dive_grading"]),
            mesh_refinement=MeshRefinement(
                tolerance=(float(mr["tolerance"][0]), float(mr["tolerance"][1])),
                max_passes=int(mr["max_passes"]),
                max_intervals=int(mr["max_intervals"]),
            ),
            stall=StallSettings.from_config(st),
            search={
                k: SearchClass(
                    starts=int(se[k]["starts"]),
                    batches=int(se[k]["batches"]),
                    refine=int(se[k]["refine"]),
                    hops=int(se[k]["hops"]),
                    patience=int(se[k]["patience"]),
                    hop_scale=float(se[k]["hop_scale"]),
                    coarse_max_iter=int(se[k]["coarse_max_iter"]),
                )
                for k in ("point_mass", "aircraft")
                if k in se
            },
            search_seed=int(se["seed"]),
            search_tolerance=float(se["tolerance"]),
            aircraft=None
            if ac is None
            else AircraftSettings(
                cg_static_margin=tuple((str(k), float(v)) for k, v in ac["cg_static_margin"].items()),
                actuators_within_database=bool(ac["actuators_within_database"]),
            ),
        )
