"""Shared pieces of the ``perchpipe`` command: its errors, the value parsers and the artifact readers.

User mistakes (a missing or wrong file, bad YAML, an unknown key, a bad number) raise
:class:`UsageError`, reported as one line ``perchpipe: error: ...`` on stderr with exit status 2;
runtime failures raise :class:`CommandFailed` (exit status 1).
"""

from __future__ import annotations

import argparse
import math
import re
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

if TYPE_CHECKING:  # heavy imports stay lazy at run time (fast -h and show)
    import pandas as pd

    from perchpipe.aero.polars import PolarTable

PROG = "perchpipe"

#: Exit statuses: a user mistake (bad arguments, wrong or missing file) and a runtime failure.
EXIT_USAGE = 2
EXIT_FAILURE = 1


class UsageError(Exception):
    """A user mistake: reported as one ``perchpipe: error:`` line, exit status 2."""


class CommandFailed(Exception):
    """A runtime failure (e.g. Snakemake failed): one ``perchpipe: error:`` line, exit status 1."""


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose errors become :class:`UsageError` (one line, no usage block)."""

    def error(self, message: str) -> NoReturn:
        raise UsageError(f"{message} (see '{self.prog} -h')")


def _one_line(text: str) -> str:
    """Collapse a (possibly multi-line) message into one line."""
    return " ".join(part.strip() for part in str(text).splitlines() if part.strip())


# --------------------------------------------------------------------------------------------
# value parsers (shared by the command line and --yaml files)
# --------------------------------------------------------------------------------------------


def _float(value: Any) -> float:
    """A finite float from a number or its text (``"1e6"`` is accepted, unlike YAML 1.1)."""
    if isinstance(value, bool):
        raise ValueError(f"expected a number, got {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"expected a number, got {value!r}") from None
    if not math.isfinite(number):
        raise ValueError(f"expected a finite number, got {value!r}")
    return number


def _positive_float(value: Any) -> float:
    number = _float(value)
    if number <= 0.0:
        raise ValueError(f"expected a positive number, got {value!r}")
    return number


def _stations(value: Any) -> int:
    """Number of Multhopp stations / trapezoid points: an integer >= 3."""
    if isinstance(value, bool):
        raise ValueError(f"expected an integer >= 3, got {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"expected an integer >= 3, got {value!r}") from None
    if not number.is_integer() or number < 3:
        raise ValueError(f"expected an integer >= 3, got {value!r}")
    return int(number)


def _positive_int(value: Any) -> int:
    number = _non_negative_int(value)
    if number < 1:
        raise ValueError(f"expected a positive integer, got {value!r}")
    return number


def _non_negative_int(value: Any) -> int:
    text = str(value).strip()
    if not re.fullmatch(r"[0-9]+", text):
        raise ValueError(f"expected a non-negative integer, got {value!r}")
    return int(text)


def _argtype(func: Callable[[Any], Any], name: str) -> Callable[[str], Any]:
    """Wrap a value parser for argparse (its ValueError message becomes the argparse error)."""

    def parse(text: str) -> Any:
        try:
            return func(text)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    parse.__name__ = name
    return parse


def _read_artifact(path_text: str, expected: str | None = None) -> tuple[Path, pd.DataFrame, dict[str, Any]]:
    """Read a perchpipe artifact (of kind ``expected``; any if None): library errors become :class:`UsageError`."""
    from perchpipe.tools.io import read_parquet

    path = Path(path_text)
    if path.is_dir():
        raise UsageError(f"{path}: is a directory, not a Parquet file")
    try:
        frame, meta = read_parquet(path, expected=expected)
    except (FileNotFoundError, ValueError) as exc:
        raise UsageError(str(exc)) from None
    except PermissionError as exc:
        raise UsageError(f"{path}: {exc.strerror or exc}") from None
    return path, frame, meta


def _read_polar(path_text: str) -> PolarTable:
    """The :class:`perchpipe.aero.polars.PolarTable` of a polar artifact (results/polars/<airfoil>.parquet)."""
    from perchpipe.aero.polars import PolarTable

    path, frame, meta = _read_artifact(path_text, expected="polars")
    try:
        return PolarTable.from_frame(frame, name=path.stem, source=str(path))
    except ValueError as exc:
        raise UsageError(f"{path}: not a section polar (artifact {meta['artifact']!r}): {exc}") from None
