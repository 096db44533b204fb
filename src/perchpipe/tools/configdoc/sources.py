"""Where the configuration reference is built from, and the reader of the comments of a YAML file."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path
from typing import Any

import yaml

#: Repository-relative paths the reference is generated from and written to.
SCHEMA = "workflow/schemas/config.schema.yaml"
CONFIG = "config/config.yaml"
OUTPUT = "config/README.md"
RULES = "workflow/rules"
SNAKEFILE = "Snakefile"
AIRCRAFT_SCHEMA = "src/perchpipe/schemas/aircraft.schema.yaml"

COMMAND = "python -m perchpipe.tools.configdoc"


def repo_root() -> Path:
    """The repository: the current directory if it holds the schema, else this source checkout."""
    cwd = Path.cwd()
    if (cwd / SCHEMA).is_file():
        return cwd
    return Path(__file__).resolve().parents[4]


def _load_yaml(path: Path) -> Any:
    with open(path, encoding="utf-8") as fh:
        return yaml.safe_load(fh)


@dataclasses.dataclass(frozen=True)
class Comment:
    """Comments of one key in a YAML file: the one on its line, and the block just above it."""

    inline: str = ""
    block: str = ""
    line: int = 0


_KEY_LINE = re.compile(r"^(?P<indent> *)(?P<key>[A-Za-z0-9_$.<>-]+):(?=\s|$)(?P<rest>.*)$")


def _split_comment(text: str) -> tuple[str, str]:
    """``(value, comment)`` of the rest of a YAML line: a ``#`` after whitespace, outside quotes."""
    quote = ""
    for i, ch in enumerate(text):
        if quote:
            if ch == quote:
                quote = ""
        elif ch in "\"'":
            quote = ch
        elif ch == "#" and (i == 0 or text[i - 1] in " \t"):
            return text[:i].rstrip(), text[i + 1 :].strip()
    return text.rstrip(), ""


def read_comments(path: Path | str) -> dict[str, Comment]:
    """Comments of every key of a block-style YAML file, by dotted path.

    A small line-based reader (PyYAML drops comments): a line ``key: value  # text`` gives the
    key's inline comment; consecutive comment lines directly above a key (no blank line between)
    give its block comment, except the file's header (a block that starts on line 1). Nesting
    follows the indentation; list items (``- ...``) are skipped.
    Enough for config/config.yaml and the aircraft files, not a YAML parser.
    """
    out: dict[str, Comment] = {}
    stack: list[tuple[int, str]] = []
    block: list[str] = []
    block_start = 0
    for lineno, raw in enumerate(Path(path).read_text(encoding="utf-8").splitlines(), start=1):
        stripped = raw.strip()
        if not stripped:
            block = []
            continue
        if stripped.startswith("#"):
            if not block:
                block_start = lineno
            block.append(stripped.lstrip("#").strip())
            continue
        match = _KEY_LINE.match(raw)
        if not match:
            block = []
            continue
        indent = len(match["indent"])
        while stack and stack[-1][0] >= indent:
            stack.pop()
        stack.append((indent, match["key"]))
        _, comment = _split_comment(match["rest"])
        if block and block_start == 1:  # the file's header comment belongs to no key
            block = []
        out[".".join(k for _, k in stack)] = Comment(inline=comment, block=" ".join(block), line=lineno)
        block = []
    return out
