"""Stage of rule ``reproduction``: read the artifacts and reference tables, write ``results/reproduction.md``.

The report's logic lives in :mod:`perchpipe.report.reproduction` (references, verdicts, the
evaluators of each chapter, rendering); this module reads the Parquet artifacts for it
(:class:`Inputs`) and writes the report (:func:`build`; :func:`run` is the rule's entry point).
Missing inputs are tolerated only where the config can switch a stage off (the simulation of a
maneuver absent from ``trim.maneuvers``: its input key is then absent); any other missing input
key or file stops the build with an error naming it.
"""

from __future__ import annotations

import hashlib
import logging
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from perchpipe.report.reproduction.evaluators_ch1 import chapter_1
from perchpipe.report.reproduction.evaluators_ch3 import chapter_3
from perchpipe.report.reproduction.inputs import Artifact
from perchpipe.report.reproduction.names import ARTIFACT_KINDS, MANEUVERS, REFERENCES, SIMULATION_PREFIX
from perchpipe.report.reproduction.references import Reference
from perchpipe.report.reproduction.render import counts, render
from perchpipe.report.reproduction.section_ch2 import chapter_2
from perchpipe.stages.reproduction_paths import ARTIFACTS, OUTPUT, standard_inputs
from perchpipe.tools.io import atomic_path, canonical_json, configure_job_log, read_parquet

__all__ = [
    "ARTIFACTS",
    "MANEUVERS",
    "OUTPUT",
    "REFERENCES",
    "Inputs",
    "Reference",
    "build",
    "config_hash",
    "run",
    "standard_inputs",
]

log = logging.getLogger(__name__)


def config_hash(config: Any) -> str:
    """Short content hash (12 hex digits of a sha256) of a canonical config slice."""
    return hashlib.sha256(canonical_json(config).encode("utf-8")).hexdigest()[:12]


class Inputs:
    """The report's inputs: every key of :data:`ARTIFACTS` and :data:`REFERENCES`, plus
    ``simulation_<maneuver>`` for each dissertation maneuver the config simulates.

    Missing required keys, unknown keys and files that do not exist raise at construction,
    naming them; artifacts are read on first use and cached.
    """

    def __init__(self, inputs: Mapping[str, str]) -> None:
        paths = {str(k): str(v) for k, v in inputs.items()}
        missing = [k for k in (*ARTIFACTS, *REFERENCES) if k not in paths]
        if missing:
            raise ValueError(
                f"reproduction: missing input(s) {', '.join(missing)} (only the simulation of a "
                "maneuver the config does not define may be absent)"
            )
        allowed = {*ARTIFACTS, *REFERENCES, *(f"{SIMULATION_PREFIX}{m}" for m in MANEUVERS)}
        unknown = sorted(set(paths) - allowed)
        if unknown:
            raise ValueError(
                f"reproduction: unknown input(s) {', '.join(unknown)}; expected {', '.join(sorted(allowed))}"
            )
        absent = [f"{k} = {p}" for k, p in paths.items() if not Path(p).is_file()]
        if absent:
            raise FileNotFoundError(f"reproduction: input file(s) not found: {'; '.join(absent)}")
        self.paths = paths
        self.reference = Reference(paths["published"], paths["claims"])
        self._cache: dict[str, Artifact] = {}

    def artifact(self, key: str) -> Artifact:
        """The artifact of input ``key`` (read once)."""
        if key not in self._cache:
            frame, meta = read_parquet(self.paths[key], expected=ARTIFACT_KINDS.get(key, "simulation"))
            self._cache[key] = Artifact(key, self.paths[key], frame, meta)
        return self._cache[key]

    def simulation(self, maneuver: str) -> Artifact | None:
        """The simulation of ``maneuver``, or None when the config does not simulate it."""
        key = f"{SIMULATION_PREFIX}{maneuver}"
        return self.artifact(key) if key in self.paths else None

    def provenance(self, key: str) -> list[str]:
        """Markdown table cells describing input ``key``: path, artifact, version, schema, hash."""
        path = self.paths[key]
        if key in REFERENCES:
            digest = hashlib.sha256(Path(path).read_bytes()).hexdigest()[:12]
            return [key, f"`{path}`", "reference table (input data)", "—", "—", f"sha256 {digest}"]
        art = self.artifact(key)
        return [
            key,
            f"`{path}`",
            str(art.meta["artifact"]),
            str(art.meta["perchpipe_version"]),
            str(art.meta["schema_version"]),
            config_hash(art.config),
        ]


def build(inputs: Mapping[str, str], output: str | Path) -> str:
    """Write the reproduction report to ``output`` (atomically) and return its text.

    ``inputs`` maps the keys of :data:`ARTIFACTS` and :data:`REFERENCES` (all required) and
    ``simulation_<maneuver>`` (one per dissertation maneuver the config simulates) to paths;
    :func:`standard_inputs` gives the workflow's mapping.
    """
    inp = Inputs(inputs)
    ref = inp.reference
    sections = [chapter_1(inp, ref), chapter_2(inp, ref), chapter_3(inp, ref)]
    text = render(sections, inp, ref)
    with atomic_path(output) as tmp:
        tmp.write_text(text, encoding="utf-8")
    total = counts([r for s in sections for r in s.rows])
    log.info("reproduction report %s: %s", output, ", ".join(f"{v} {n}" for v, n in total.items()))
    return text


def run(*, inputs: Mapping[str, str], output: str, log: str | None = None) -> str:
    """Entry point of rule ``reproduction``: :func:`build` with the job's log."""
    configure_job_log(log)
    return build(inputs, output)
