"""A strict YAML reader for the pipeline's input files: duplicate keys are errors, not overwrites.

PyYAML's ``safe_load`` silently keeps the *last* of two equal keys in a mapping, so a file with
``span_m`` written twice (say, a value pasted below an old one) loads without complaint and the
first value is lost. :func:`load_yaml` reads a file with the safe loader, plus:

* a key that appears twice in the same mapping is an error naming both lines
  (``file:12: duplicate key 'span_m' (first defined on line 9)``); the merge key ``<<`` may repeat,
  and a key given explicitly may override one a ``<<`` merge brings in, as YAML intends;
* a syntax error names the file and the 1-based line and column where the parser stopped;
* the document must be a mapping (an empty file, a list or a bare scalar is an error).

Every problem is a :class:`YAMLFileError` (a ``ValueError``) whose message is
``<file>:<line>: <reason>`` and whose attributes carry the parts. The module is generic: nothing
in it knows about aircraft or configs, so any YAML input of the pipeline can use it::

    from perchpipe.tools.strict_yaml import load_yaml, YAMLFileError
    data = load_yaml("config/config.yaml")            # dict, or YAMLFileError
    data = load_yaml(abs_path, name="config/x.yaml")  # messages say "config/x.yaml:..."
    data = loads_yaml(text, name="<string>")          # the same for text in memory

Values are the safe loader's (YAML 1.1: ``1e6`` is a string, ``yes`` a bool); checking them is the
job of a schema.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

__all__ = ["YAMLFileError", "load_yaml", "loads_yaml"]


class YAMLFileError(ValueError):
    """A YAML file that cannot be read strictly; the message is ``<file>:<line>: <reason>``.

    ``file`` is the name shown, ``line`` the 1-based line (``None`` if unknown, e.g. an unreadable
    file) and ``reason`` the message without the location.
    """

    def __init__(self, file: str, line: int | None, reason: str) -> None:
        self.file, self.line, self.reason = file, line, reason
        super().__init__(f"{file}:{line}: {reason}" if line is not None else f"{file}: {reason}")


class _DuplicateKey(yaml.MarkedYAMLError):
    """Raised inside the loader; turned into a :class:`YAMLFileError` by :func:`loads_yaml`."""


class _StrictLoader(yaml.SafeLoader):
    """The safe loader, refusing a key that appears twice in one mapping."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: dict[Any, int] = {}
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue  # `<<: *anchor` may repeat; its keys may be overridden (YAML merge semantics)
            key = self.construct_object(key_node, deep=True)
            try:
                first = seen.get(key)
            except TypeError:  # an unhashable key: the safe loader reports it below
                continue
            if first is not None:
                raise _DuplicateKey(
                    problem=f"duplicate key {key!r} (first defined on line {first + 1})",
                    problem_mark=key_node.start_mark,
                )
            seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep=deep)


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _StrictLoader.construct_mapping)


def _reason(err: yaml.MarkedYAMLError) -> str:
    """The parser's own words, with the column and any context it gives."""
    mark = err.problem_mark
    text = str(err.problem or "invalid YAML")
    if isinstance(err, _DuplicateKey):
        return text
    where = f" (column {mark.column + 1})" if mark is not None else ""
    context = ""
    if err.context:
        cmark = err.context_mark
        context = f", {err.context}" + (f" on line {cmark.line + 1}" if cmark is not None else "")
    return f"YAML syntax error: {text}{where}{context}"


def loads_yaml(text: str, name: str = "<string>") -> dict[Any, Any]:
    """Parse YAML ``text`` strictly (see the module docstring); ``name`` is the file in messages.

    Returns the top-level mapping; raises :class:`YAMLFileError` on a syntax error, a duplicate
    key or a document that is not a mapping.
    """
    try:
        data = yaml.load(text, Loader=_StrictLoader)  # a SafeLoader subclass: no arbitrary objects
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        raise YAMLFileError(name, mark.line + 1 if mark is not None else None, _reason(err)) from None
    except yaml.reader.ReaderError as err:  # a character YAML does not allow; no mark, a position
        line = text.count("\n", 0, max(err.position, 0)) + 1
        raise YAMLFileError(name, line, f"YAML syntax error: unacceptable character #x{err.character:04x}") from None
    except yaml.YAMLError as err:
        raise YAMLFileError(name, None, f"YAML error: {err}") from None
    if not isinstance(data, dict):
        what = "an empty document" if data is None else f"a {type(data).__name__}"
        raise YAMLFileError(name, 1, f"expected a mapping of keys at the top level, got {what}")
    return data


def load_yaml(path: str | Path, *, name: str | None = None) -> dict[Any, Any]:
    """Read the YAML file ``path`` strictly (see the module docstring) and return its mapping.

    ``name`` is how messages call the file (default: ``path`` as given), for example the path
    relative to the repository when ``path`` is absolute. Raises :class:`YAMLFileError` (a
    ``ValueError``) with ``<name>:<line>: <reason>``; an unreadable file has no line.
    """
    shown = str(path) if name is None else name
    try:
        data = Path(path).read_bytes()
    except OSError as err:
        raise YAMLFileError(shown, None, f"cannot read the file: {err.strerror or err}") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        column = err.start - data.rfind(b"\n", 0, err.start)
        raise YAMLFileError(
            shown,
            data.count(b"\n", 0, err.start) + 1,
            f"not UTF-8 text: byte 0x{data[err.start]:02x} at column {column} (save the file as UTF-8)",
        ) from None
    return loads_yaml(text, shown)
