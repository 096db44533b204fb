"""What the evaluators read: an artifact (frame and provenance) and the report's inputs as a protocol.

:class:`perchpipe.stages.reproduction.Inputs` implements :class:`ReportInputs` by reading the
Parquet artifacts; the evaluators and the renderer see only this interface.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

import pandas as pd

if TYPE_CHECKING:
    from perchpipe.report.reproduction.references import Reference

__all__ = ["Artifact", "ReportInputs"]


@dataclass(frozen=True)
class Artifact:
    """One Parquet artifact: its frame and its provenance record."""

    key: str
    path: str
    frame: pd.DataFrame
    meta: Mapping[str, Any]

    @property
    def config(self) -> Mapping[str, Any]:
        """The config slice the artifact was computed from."""
        return self.meta["config"]

    @property
    def extra(self) -> Mapping[str, Any]:
        """The artifact's extra metadata (e.g. the trim optimum, a simulation's outcome)."""
        return self.meta["extra"]


class ReportInputs(Protocol):
    """The report's inputs: input key -> path, the reference tables, and the artifacts read on demand."""

    paths: Mapping[str, str]
    reference: Reference

    def artifact(self, key: str) -> Artifact:
        """The artifact of input ``key`` (read once)."""
        ...

    def simulation(self, maneuver: str) -> Artifact | None:
        """The simulation of ``maneuver``, or None when the config does not simulate it."""
        ...

    def provenance(self, key: str) -> list[str]:
        """Markdown table cells describing input ``key``: path, artifact, version, schema, hash."""
        ...
