"""The validation examples: invalid edits of the default config and the messages Snakemake's validator gives."""

from __future__ import annotations

import copy
import dataclasses
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from perchpipe.tools.configdoc.sources import CONFIG, SCHEMA, SNAKEFILE, _load_yaml, repo_root


@dataclasses.dataclass(frozen=True)
class Example:
    """One invalid edit of the default config and the validator's message."""

    title: str
    yaml_edit: str
    message: str
    elide_after: int | None = None  # show only this many lines, then the "On instance" line


def _invalid_configs(config: Mapping[str, Any]) -> list[tuple[str, str, dict[str, Any], int | None]]:
    out = []
    bad = copy.deepcopy(dict(config))
    value = yaml.safe_load("1e-8")  # YAML 1.1: no dot, no exponent sign -> a string
    bad.setdefault("simulation", {})["rtol"] = value
    out.append(
        ("A float written without a point (YAML 1.1 reads `1e-8` as a string)", "simulation:\n  rtol: 1e-8", bad, None)
    )
    bad = copy.deepcopy(dict(config))
    bad.setdefault("wing_study", {})["m"] = 2
    out.append(("A value out of range", "wing_study:\n  m: 2", bad, None))
    bad = copy.deepcopy(dict(config))
    stab = dict(bad.get("stability") or {})
    stab["fd_step"] = stab.pop("fd_step_deg", 0.01)
    bad["stability"] = stab
    out.append(
        (
            "A misspelt key (the message then also prints the section's whole schema, cut here)",
            "stability:\n  fd_step: 0.01",
            bad,
            2,
        )
    )
    return out


def validation_examples(
    root: Path | str | None = None, schema_path: Path | str | None = None, config: Mapping[str, Any] | None = None
) -> list[Example]:
    """Invalid edits of the default config run through ``snakemake.utils.validate`` -- the
    function the Snakefile calls -- with the message it raises (``str`` of its WorkflowError)."""
    from snakemake.utils import validate

    root = Path(root) if root is not None else repo_root()
    schema_path = Path(schema_path) if schema_path is not None else root / SCHEMA
    config = config if config is not None else _load_yaml(root / CONFIG)
    examples = []
    for title, edit, bad, elide in _invalid_configs(config):
        try:
            validate(bad, str(schema_path))
        except Exception as exc:  # snakemake's WorkflowError
            examples.append(Example(title, edit, str(exc), elide))
        else:
            raise AssertionError(f"the validator accepted the invalid config of example {title!r}")
    return examples


def _shown_message(example: Example) -> str:
    """The message as shown: whole, or its first ``elide_after`` lines, ``…`` and the lines from
    the last ``On instance`` on."""
    if example.elide_after is None:
        return example.message
    lines = example.message.splitlines()
    tail = [i for i, line in enumerate(lines) if line.startswith("On instance")]
    return "\n".join(lines[: example.elide_after] + ["…"] + (lines[tail[-1] :] if tail else []))


def _validate_line(root: Path) -> int:
    for lineno, line in enumerate((root / SNAKEFILE).read_text(encoding="utf-8").splitlines(), start=1):
        if re.match(r"\s*validate\(config,", line):
            return lineno
    return 0
