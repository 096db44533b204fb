"""Artifact I/O: atomic Parquet files that carry their provenance (canonical config slices: tools.canonical).

Every table perchpipe produces is a Parquet file whose Arrow schema metadata holds, under the key
``b"perchpipe"``, a JSON object::

    {"artifact": ..., "schema_version": ..., "perchpipe_version": ...,
     "config": <the canonical config slice the artifact was computed from>, "extra": {...}}

The files open with plain ``pandas.read_parquet``; :func:`read_parquet` also returns the metadata.
"""

from __future__ import annotations

import contextlib
import json
import math
import numbers
import os
import tempfile
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import Any

import pandas as pd

from perchpipe import __version__
from perchpipe.tools.canonical import canonical, canonical_json, json_data

__all__ = [
    "METADATA_KEY",
    "ArtifactKindError",
    "atomic_path",
    "canonical",
    "canonical_json",
    "configure_job_log",
    "read_parquet",
    "write_parquet",
]

#: Key of the perchpipe provenance record in the Arrow schema metadata.
METADATA_KEY = b"perchpipe"

_REQUIRED_META = ("artifact", "schema_version", "perchpipe_version", "config", "extra")

PathLike = str | os.PathLike[str]


# --------------------------------------------------------------------------------------------
# atomic writes
# --------------------------------------------------------------------------------------------


def _fsync_dir(directory: Path) -> None:
    """Best-effort fsync of a directory so a rename inside it is durable."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_path(path: PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success move it onto ``path`` atomically.

    The parent directory is created. The temporary file lives in the same directory (so the
    final ``os.replace`` is an atomic rename on one file system), is hidden, and keeps the
    target's suffix (so tools that look at the extension still work). On success the file is
    fsynced, given the usual permissions (0666 minus the umask) and renamed onto ``path``; if the
    body raises, the temporary file is removed and ``path`` is left untouched::

        with atomic_path(out) as tmp:
            fig.savefig(tmp, format="png")
    """
    target = Path(path)
    directory = target.parent
    directory.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(dir=directory, prefix=f".{target.name}.", suffix=f".tmp{target.suffix}")
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        if not tmp.exists():
            raise FileNotFoundError(f"nothing was written to the temporary file for {target}")
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise
    _fsync_dir(directory)


# --------------------------------------------------------------------------------------------
# Parquet artifacts
# --------------------------------------------------------------------------------------------


def write_parquet(
    df: pd.DataFrame,
    path: PathLike,
    *,
    artifact: str,
    config_slice: Mapping[str, Any],
    schema_version: int = 1,
    extra: Mapping[str, Any] | None = None,
) -> None:
    """Write ``df`` to ``path`` as Parquet, atomically, with the perchpipe provenance record.

    ``config_slice`` is stored in :func:`canonical` form; ``extra`` (free-form JSON data, e.g.
    solver statuses or reference values) as given. The parent directory is created.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    if not isinstance(df, pd.DataFrame):
        raise TypeError(f"write_parquet({path}): expected a pandas DataFrame, got {type(df).__name__}")
    if not isinstance(artifact, str) or not artifact:
        raise ValueError(f"write_parquet({path}): artifact must be a non-empty string")
    if isinstance(schema_version, bool) or not isinstance(schema_version, numbers.Integral):
        raise TypeError(f"write_parquet({path}): schema_version must be an int")

    record = {
        "artifact": artifact,
        "schema_version": int(schema_version),
        "perchpipe_version": __version__,
        "config": canonical(config_slice),
        "extra": json_data(dict(extra or {}), "extra"),
    }
    table = pa.Table.from_pandas(df)
    metadata = dict(table.schema.metadata or {})
    metadata[METADATA_KEY] = json.dumps(record, sort_keys=True, allow_nan=False).encode("utf-8")
    table = table.replace_schema_metadata(metadata)
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp)


class ArtifactKindError(ValueError):
    """A perchpipe artifact of another kind than a stage reads: a file of the wrong kind given as an input.

    ``path``, ``expected`` (the accepted kinds) and ``found`` (the file's ``artifact``) are kept as
    attributes; the message names all three.
    """

    def __init__(self, path: PathLike, expected: tuple[str, ...], found: str) -> None:
        self.path, self.expected, self.found = str(path), expected, found
        kinds = " or ".join(expected)
        article = "an" if kinds[:1].lower() in "aeiou" else "a"
        super().__init__(
            f"{self.path}: expected {article} {kinds} artifact, found {found} "
            "(a file of the wrong kind was given as this input)"
        )


def _kind_matches(found: str, kind: str) -> bool:
    """Whether artifact kind ``found`` is ``kind`` or one of its sub-kinds (``polars`` covers ``polars/airfoil``)."""
    return found == kind or found.startswith(kind + "/")


def _expected_kinds(path: Path, expected: str | Iterable[str]) -> tuple[str, ...]:
    kinds = (expected,) if isinstance(expected, str) else tuple(expected)
    if not kinds or not all(isinstance(k, str) and k for k in kinds):
        raise TypeError(
            f"read_parquet({path}): expected must be a non-empty kind string or a tuple of them, got {expected!r}"
        )
    return kinds


def read_parquet(path: PathLike, *, expected: str | Iterable[str] | None = None) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Read a perchpipe Parquet artifact: return ``(frame, metadata)``.

    Raises ``FileNotFoundError`` if ``path`` does not exist and ``ValueError`` (naming the file)
    if it is not Parquet or carries no valid perchpipe provenance record.

    ``expected`` (a stage reading its input): the artifact kind(s) accepted, a string or a tuple
    of strings; a kind also accepts its sub-kinds (``"polars"`` accepts ``"polars/airfoil"``).
    Another kind raises :class:`ArtifactKindError` (a ``ValueError``) naming the expected and the
    found kind, before the table is converted. ``None`` (the default) accepts any kind.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = Path(path)
    kinds = None if expected is None else _expected_kinds(path, expected)
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such file")
    try:
        table = pq.read_table(path)
    except (pa.ArrowException, OSError) as exc:
        raise ValueError(f"{path}: not a perchpipe artifact (not a readable Parquet file: {exc})") from exc
    raw = (table.schema.metadata or {}).get(METADATA_KEY)
    if raw is None:
        raise ValueError(
            f"{path}: not a perchpipe artifact (no {METADATA_KEY.decode()!r} key in the Parquet schema metadata)"
        )
    try:
        meta = json.loads(raw)
    except ValueError as exc:
        raise ValueError(f"{path}: corrupt perchpipe metadata (invalid JSON: {exc})") from exc
    if not isinstance(meta, dict) or any(key not in meta for key in _REQUIRED_META):
        raise ValueError(
            f"{path}: corrupt perchpipe metadata (expected a JSON object with keys {', '.join(_REQUIRED_META)})"
        )
    if kinds is not None and not any(_kind_matches(str(meta["artifact"]), k) for k in kinds):
        raise ArtifactKindError(path, kinds, str(meta["artifact"]))
    return table.to_pandas(), meta


def configure_job_log(path: PathLike | None) -> None:
    """Send perchpipe's log records (and Python warnings, e.g. solver warnings) to a job's log file."""
    import logging

    if path is None:
        return
    handler = logging.FileHandler(path, mode="w")
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s"))
    root = logging.getLogger("perchpipe")
    root.addHandler(handler)
    root.setLevel(logging.INFO)
    logging.captureWarnings(True)
    logging.getLogger("py.warnings").addHandler(handler)


class Progress:
    """Progress of a long job as log lines with a rate and an ETA (issue 6: the ``log:`` files).

    ``update(n)`` counts work done; a line ``label: done/total unit (pct), rate unit/s,
    elapsed, ETA`` is logged at the first update, then at most every ``every_s`` seconds, and
    always at the last one. ``clock`` is injectable for tests."""

    def __init__(
        self, logger: Any, label: str, total: int, *, unit: str = "cases", every_s: float = 10.0, clock: Any = None
    ) -> None:
        import time

        self.logger, self.label, self.total, self.unit, self.every_s = logger, label, int(total), unit, float(every_s)
        self.clock = clock or time.perf_counter
        self.start = self.clock()
        self.done = 0
        self._last: float | None = None

    def line(self) -> str:
        elapsed = max(self.clock() - self.start, 1e-12)
        rate = self.done / elapsed
        pct = 100.0 * self.done / self.total if self.total else 100.0
        eta = (self.total - self.done) / rate if rate > 0 else float("inf")
        return (
            f"{self.label}: {self.done}/{self.total} {self.unit} ({pct:.0f} %), {rate:.3g} {self.unit}/s, "
            f"elapsed {_duration(elapsed)}, ETA {_duration(eta)}"
        )

    def update(self, n: int = 1) -> None:
        self.done += int(n)
        now = self.clock()
        if self._last is None or now - self._last >= self.every_s or self.done >= self.total:
            self._last = now
            self.logger.info(self.line())


def _duration(seconds: float) -> str:
    """``95.2`` → ``"1 min 35 s"``; infinite → ``"unknown"``."""
    if not math.isfinite(seconds):
        return "unknown"
    minutes, s = divmod(int(round(seconds)), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours} h {minutes} min" if hours else (f"{minutes} min {s} s" if minutes else f"{seconds:.1f} s")
