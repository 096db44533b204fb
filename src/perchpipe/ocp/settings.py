"""The transcription and solver settings of a trajectory optimisation, as small frozen objects.

The problem itself (vehicle, bounds, boundary conditions, costs) is the problem class of
:mod:`perchpipe.ocp.point_mass` or :mod:`perchpipe.ocp.aircraft`; these two say how it is
transcribed and solved. The stage builds them once from its typed settings.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from perchpipe.ocp.mixing import MIXING_TRANSCRIPTIONS
from perchpipe.ocp.transcription import graded_mesh

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class TranscriptionSettings:
    """Meshes of the climb and dive phases, control smoothing ε and the mixing-state treatment.

    ``climb_mesh``/``dive_mesh`` (normalised nodes from 0 to 1, e.g. after
    :func:`perchpipe.ocp.refinement.refine_mesh`) replace the graded meshes of ``n_climb`` and
    ``n_dive`` intervals. ``mixing``: "exponential" or "hermite-simpson" (the aircraft only)."""

    n_climb: int = 40
    n_dive: int = 30
    climb_grading: float = 0.5
    dive_grading: float = 0.5
    control_smoothing: float = 1e-3
    mixing: str = "exponential"
    climb_mesh: tuple[float, ...] | None = None
    dive_mesh: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        if self.mixing not in MIXING_TRANSCRIPTIONS:
            raise ValueError(f"mixing_transcription must be one of {MIXING_TRANSCRIPTIONS}, got {self.mixing!r}")

    def mesh(self, phase: str) -> FloatArray:
        """The normalised mesh of ``phase`` ("climb" or "dive")."""
        given = self.climb_mesh if phase == "climb" else self.dive_mesh
        if given is not None:
            return np.asarray(given, dtype=float)
        if phase == "climb":
            return graded_mesh(self.n_climb, self.climb_grading)
        return graded_mesh(self.n_dive, self.dive_grading)

    def with_meshes(self, dive: FloatArray | None, climb: FloatArray | None) -> TranscriptionSettings:
        """These settings on explicit meshes (None keeps a phase's)."""
        return replace(
            self,
            dive_mesh=self.dive_mesh if dive is None else tuple(float(v) for v in dive),
            climb_mesh=self.climb_mesh if climb is None else tuple(float(v) for v in climb),
        )


@dataclass(frozen=True)
class SolverSettings:
    """IPOPT option overrides and the multistart of a solve.

    ``ipopt_options`` go on top of the problem family's defaults (:mod:`perchpipe.ocp.solver`);
    ``joint_ipopt_options`` on top of those for the joint perch NLP only; ``dive_max_iter`` caps
    the sequential dive (the secondary objective). ``n_starts`` cold guesses per point-mass
    solve (:func:`perchpipe.ocp.point_mass.climb_collocation`; the global search is
    :mod:`perchpipe.ocp.point_mass_search`)."""

    ipopt_options: Mapping[str, Any] = field(default_factory=dict)
    joint_ipopt_options: Mapping[str, Any] = field(default_factory=dict)
    dive_max_iter: int = 300
    n_starts: int = 1

    def with_options(self, options: Mapping[str, Any]) -> SolverSettings:
        """These settings with ``options`` over the IPOPT overrides."""
        return replace(self, ipopt_options={**self.ipopt_options, **options})


@dataclass(frozen=True)
class RefinementSettings:
    """Mesh refinement on per-interval defects: tolerance (flight states, mixing states),
    passes, the largest mesh, and the cost rise that counts as another local optimum."""

    tolerance: tuple[float, float] = (1e-2, 5e-2)
    max_passes: int = 2
    max_intervals: int = 160
    basin_tolerance: float = 5e-3
