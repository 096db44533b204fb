"""Generate ``config/README.md``, the configuration reference, from the config schema and the workflow.

Run ``python -m perchpipe.tools.configdoc`` in the repository to rewrite the file (atomically), or
``python -m perchpipe.tools.configdoc --check`` to exit 1 with a one-line message when it is out of date.

Where each part of the reference comes from:

* **the key table** (key, type, allowed values, default, unit, description): the schema
  ``workflow/schemas/config.schema.yaml`` (:mod:`~perchpipe.tools.configdoc.keys`). A unit comes
  from the key name's suffix (``_deg``, ``_m``, ...), else a trailing ``[unit]`` of its
  description, else its grid's or mapping's (``tests/test_configdoc.py`` checks that the
  ``[unit]`` comments of ``config.yaml`` agree). The **config.yaml** column is the value the
  default study sets.
* **used by**: the config each rule declares its jobs receive (``CONFIG_USES`` of
  ``workflow/rules/*.smk``, from which the params are built), read by parsing the workflow with
  Snakemake (:mod:`~perchpipe.tools.configdoc.rules`); **what reruns downstream**: the rule graph
  Snakemake builds for the workflow (``snakemake --rulegraph``).
* **validation examples**: invalid configs run through ``snakemake.utils.validate``, the
  validator the ``Snakefile`` calls (:mod:`~perchpipe.tools.configdoc.examples`).
* **the aircraft file**: its own schema (``src/perchpipe/schemas/aircraft.schema.yaml``) and the
  comments beside its keys (:func:`~perchpipe.tools.configdoc.sources.read_comments`).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from perchpipe.tools.configdoc.examples import Example, _validate_line, validation_examples
from perchpipe.tools.configdoc.keys import SchemaKey, comment_unit, iter_keys, unit_of
from perchpipe.tools.configdoc.render import render
from perchpipe.tools.configdoc.rules import (
    KEY_NOTES,
    KeyNote,
    RuleData,
    Use,
    aircraft_consumers,
    consumers,
    downstream,
    rule_data,
    rule_params,
)
from perchpipe.tools.configdoc.sources import (
    COMMAND,
    CONFIG,
    OUTPUT,
    RULES,
    SCHEMA,
    Comment,
    read_comments,
    repo_root,
)

__all__ = [
    "CONFIG",
    "KEY_NOTES",
    "OUTPUT",
    "SCHEMA",
    "Comment",
    "Example",
    "KeyNote",
    "RuleData",
    "SchemaKey",
    "Use",
    "_validate_line",
    "aircraft_consumers",
    "check",
    "comment_unit",
    "consumers",
    "downstream",
    "iter_keys",
    "main",
    "read_comments",
    "render",
    "rule_data",
    "rule_params",
    "unit_of",
    "validation_examples",
    "write",
]


def check(root: Path | str | None = None) -> str | None:
    """``None`` if config/README.md is what :func:`render` gives, else a one-line reason."""
    root = Path(root) if root is not None else repo_root()
    target = root / OUTPUT
    if not target.is_file():
        return f"{OUTPUT} is missing; run `{COMMAND}`"
    if target.read_text(encoding="utf-8") != render(root):
        return f"{OUTPUT} is out of date with {SCHEMA}, {CONFIG} or {RULES}/; run `{COMMAND}`"
    return None


def write(root: Path | str | None = None) -> Path:
    """Write config/README.md atomically (:func:`perchpipe.tools.io.atomic_path`); returns its path."""
    from perchpipe.tools.io import atomic_path

    root = Path(root) if root is not None else repo_root()
    text = render(root)
    target = root / OUTPUT
    with atomic_path(target) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return target


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog=COMMAND, description=f"Generate {OUTPUT}, the configuration reference, from {SCHEMA}."
    )
    parser.add_argument(
        "--check", action="store_true", help=f"do not write; exit 1 with a one-line message if {OUTPUT} is out of date"
    )
    parser.add_argument(
        "--root",
        type=Path,
        default=None,
        help="repository root (default: the current directory if it holds the schema, else this source checkout)",
    )
    args = parser.parse_args(argv)
    if args.check:
        problem = check(args.root)
        if problem:
            print(f"{COMMAND}: {problem}", file=sys.stderr)
            return 1
        return 0
    target = write(args.root)
    print(f"wrote {target}")
    return 0
