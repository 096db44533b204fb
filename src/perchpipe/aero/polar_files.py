"""Strict readers of user polar files: XFOIL polar output and CSV (Ch. 2: the section polars).

:func:`read_polar_file` turns a file into a :class:`perchpipe.aero.polars.PolarTable`. Every
malformed file raises :class:`PolarFileError` with the message ``"<file>:<line>: <reason>"``:
input files are UTF-8 text (:func:`read_input_text` drops a byte-order mark, reads CRLF and CR
line ends as LF, names the line of a non-UTF-8 byte and refuses a Parquet artifact given as
input), and a row cut short, misaligned or truncated is caught where it is.
"""

from __future__ import annotations

import codecs
import csv
import logging
import math
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from perchpipe.aero.polars import PolarTable

__all__ = ["InputFileError", "PolarFileError", "read_input_text", "read_polar_file"]

log = logging.getLogger("perchpipe.aero.polars")

PathLike = str | Path


class InputFileError(ValueError):
    """A malformed input file: the message is ``"<file>:<line>: <reason>"``."""

    def __init__(self, path: PathLike, line: int, reason: str) -> None:
        self.path = str(path)
        self.line = int(line)
        self.reason = reason
        super().__init__(f"{self.path}:{self.line}: {reason}")


class PolarFileError(InputFileError):
    """A polar file (XFOIL or CSV) that cannot be read: ``"<file>:<line>: <reason>"``."""


def read_input_text(path: Path, error: type[InputFileError], what: str) -> str:
    """The text of a UTF-8 input file: a byte-order mark dropped, CRLF and CR line ends read as LF.

    Bytes that are not UTF-8 raise ``error`` at their line (a silent replacement character
    would surface later as a confusing "non-numeric value" or "missing column").
    """
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: {what} not found") from None
    if data.startswith(b"PAR1"):
        raise error(
            path,
            1,
            f"a Parquet file, not a {what} (XFOIL polar output or CSV text); a polar artifact "
            "of results/polars/ is an output, not an input",
        )
    data = data.removeprefix(codecs.BOM_UTF8)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line_start = data.rfind(b"\n", 0, exc.start) + 1
        raise error(
            path,
            data.count(b"\n", 0, exc.start) + 1,
            f"not UTF-8 text: byte 0x{data[exc.start]:02x} at column {exc.start - line_start + 1} "
            "(save the file as UTF-8)",
        ) from None
    return text.replace("\r\n", "\n").replace("\r", "\n")


_XFOIL_RE = re.compile(r"\bRe\s*=\s*([-+]?\d+(?:\.\d*)?|[-+]?\.\d+)\s*e\s*([-+]?\d+)", re.IGNORECASE)
_XFOIL_NCRIT = re.compile(r"\bNcrit\s*=\s*([-+]?\d+(?:\.\d*)?)", re.IGNORECASE)
_XFOIL_NAME = re.compile(r"Calculated polar for:\s*(.*\S)", re.IGNORECASE)


def read_polar_file(path: PathLike, *, reynolds: float | None = None) -> PolarTable:
    """Read a user polar: XFOIL polar output or CSV. Returns a :class:`PolarTable`.

    * XFOIL (``.pol``, ``.txt``, or any file with an XFOIL header): ``Re = 1.000 e 6`` in the
      header, the table ``alpha CL CD CDp CM ...`` after the dashed line; one Re, no flap
      (nf = nr = 1, flap 0°).
    * CSV (``.csv``): header ``alpha_deg, cl, cd, cm`` plus optional ``flap_deg``, ``Re``,
      ``confidence`` (other columns are ignored, ``#`` lines are comments). The (flap, Re)
      blocks must form a full grid with the same alpha values, alpha increasing in file order
      within each block. Without an ``Re`` column the table has one Re: ``reynolds`` if given,
      else NaN (Reynolds-independent).

    Every data row must have the header's field count. XFOIL writes fixed-width columns (right
    aligned under the dashed line): when the first row keeps that layout every row must, so a
    row cut inside a field or edited out of alignment is caught. A file whose last line has no
    final newline may be cut inside its last field: if that field has fewer decimals than the
    same column on the rows above, the file is rejected as truncated (end it with a newline if the
    value is complete). The file must be UTF-8 (a byte-order mark is dropped; CRLF is fine).

    A malformed file raises :class:`PolarFileError` (``"<file>:<line>: <reason>"``): missing
    column, wrong field count, misaligned or truncated row, non-numeric value, NaN or infinity,
    non-monotonic alpha within a block, incomplete grid, empty file, non-UTF-8 bytes, unknown
    format.
    """
    path = Path(path)
    text = read_input_text(path, PolarFileError, "polar file")
    lines = text.split("\n")
    if not any(line.strip() for line in lines):
        raise PolarFileError(path, 1, "empty file: no polar data")
    # a row cut inside a field can only be the file's last line, and only if no newline ends it
    cut = len(lines) if lines[-1].strip() else 0
    suffix = path.suffix.lower()
    looks_xfoil = any(_xfoil_header(line) for line in lines)
    if suffix == ".csv":
        return _read_csv(path, lines, reynolds, cut)
    if suffix in (".pol", ".txt") or looks_xfoil:
        return _read_xfoil(path, lines, cut)
    first = next(i for i, line in enumerate(lines, start=1) if line.strip())
    if "alpha_deg" in lines[first - 1] and "," in lines[first - 1]:
        return _read_csv(path, lines, reynolds, cut)
    raise PolarFileError(
        path,
        first,
        f"unknown polar format (suffix {path.suffix or 'none'!r}): expected an XFOIL polar "
        "(.pol/.txt, header with 'Re = ... e 6' and an 'alpha CL CD ... CM' table) or a CSV with "
        "columns alpha_deg, cl, cd, cm",
    )


def _xfoil_header(line: str) -> bool:
    tokens = line.split()
    return bool(tokens) and tokens[0].lower() == "alpha" and "cl" in (t.lower() for t in tokens)


def _number(path: Path, lineno: int, token: str, column: str) -> float:
    try:
        value = float(token)
    except ValueError:
        raise PolarFileError(path, lineno, f"non-numeric value {token!r} in column {column}") from None
    if math.isnan(value):
        raise PolarFileError(path, lineno, f"NaN in column {column}")
    if not math.isfinite(value):
        raise PolarFileError(path, lineno, f"non-finite value {token!r} in column {column}")
    return value


def _decimals(token: str) -> int:
    """Digits after the decimal point of a number as written (``"-0.0541"`` → 4, ``"1e-3"`` → 0)."""
    mantissa = re.split("[eE]", token, maxsplit=1)[0]
    return len(mantissa.partition(".")[2])


def _check_cut(path: Path, lineno: int, token: str, column: str, above: Sequence[str]) -> None:
    """Reject the file's unterminated last line if its last field looks cut: fewer decimals than every row above."""
    try:
        if not above or not all(math.isfinite(float(t)) for t in above):
            return
    except ValueError:
        return  # not a numeric column: no precision to compare
    digits = {_decimals(t) for t in above}
    if len(digits) == 1 and (not token or _decimals(token) < (want := digits.pop())):
        found = (
            "is empty" if not token else f"{token!r} has {_decimals(token)} decimals where the rows above have {want}"
        )
        raise PolarFileError(
            path,
            lineno,
            f"truncated file: the last line has no final newline and its last field (column {column}) {found}: "
            "the row was cut inside that field (if the value is complete, end the file with a newline)",
        )


def _right_edges(line: str) -> list[int]:
    return [m.end() for m in re.finditer(r"\S+", line)]


def _read_xfoil(path: Path, lines: list[str], cut: int = 0) -> PolarTable:
    """An XFOIL polar; ``cut``: the line number of an unterminated last line (0: the file ends with a newline)."""
    header = next((i for i, line in enumerate(lines, start=1) if _xfoil_header(line)), None)
    if header is None:
        first = next(i for i, line in enumerate(lines, start=1) if line.strip())
        raise PolarFileError(path, first, "not an XFOIL polar: no 'alpha CL CD CDp CM ...' table header")
    head_text = "\n".join(lines[: header - 1])
    m = _XFOIL_RE.search(head_text)
    if m is None:
        raise PolarFileError(path, header, "missing 'Re = <mantissa> e <exponent>' in the header above the table")
    re_value = float(m.group(1)) * 10.0 ** int(m.group(2))
    if not re_value > 0:
        raise PolarFileError(
            path,
            head_text[: m.start()].count("\n") + 1,
            f"Re = {re_value:g}: an inviscid polar has no drag; give a viscous polar",
        )
    names = lines[header - 1].split()
    tokens = [t.lower() for t in names]
    cols = {}
    for want, label in (("alpha", "alpha"), ("cl", "CL"), ("cd", "CD"), ("cm", "CM")):
        if want not in tokens:
            raise PolarFileError(path, header, f"missing column {label} in the table header")
        cols[want] = tokens.index(want)
    dashed = lines[header] if header < len(lines) else ""
    if not set(dashed.strip()) <= {"-", " "} or not dashed.strip():
        raise PolarFileError(path, header + 1, "expected the dashed line '------- --------' under the table header")
    # The dashed line draws one rule per column, right-aligned with XFOIL's fixed-width fields; it
    # sets the field count (a header name may hold a space, e.g. XFLR5's "Top Xtr").
    rules = _right_edges(dashed)
    n_fields = len(rules)
    if n_fields <= max(cols.values()):
        raise PolarFileError(
            path,
            header + 1,
            f"the dashed line rules {n_fields} columns, but the header names {len(names)} ({' '.join(names)})",
        )
    labels = names if len(names) == n_fields else [f"{i + 1}" for i in range(n_fields)]
    data_lines = [i for i in range(header + 2, len(lines) + 1) if lines[i - 1].strip()]
    # fixed width: the first row's fields end where the rules do, all shifted alike if at all (older
    # files draw the rules one character left of the fields)
    layout = _right_edges(lines[data_lines[0] - 1]) if data_lines else []
    if "\t" in dashed or len(layout) != n_fields or len({e - r for e, r in zip(layout, rules)}) != 1:
        layout = []  # free format: no column positions to check
    alphas: list[float] = []
    data: dict[str, list[float]] = {"cl": [], "cd": [], "cm": []}
    last_fields: list[str] = []
    last_line = header + 1
    for lineno in data_lines:
        raw = lines[lineno - 1]
        line = raw.strip()
        fields = line.split()
        final = lineno == cut
        if len(fields) != n_fields:
            raise PolarFileError(
                path,
                lineno,
                f"expected {n_fields} fields ({' '.join(labels)}) as in the table header, got {len(fields)}: {line!r}"
                + (" (the file ends inside this row: it is truncated)" if final else ""),
            )
        if layout and (edges := _right_edges(raw)) != layout:
            k = next(i for i, (e, want) in enumerate(zip(edges, layout)) if e != want)
            why = (
                "the file ends inside this field: it is truncated"
                if final and k == n_fields - 1
                else "XFOIL writes fixed-width columns: the row is cut short or edited out of alignment"
            )
            raise PolarFileError(
                path,
                lineno,
                f"field {labels[k]} ({fields[k]!r}) ends at character {edges[k]}, but the table's column ends at "
                f"character {layout[k]} (as on line {data_lines[0]}): {why}",
            )
        if final:
            _check_cut(path, lineno, fields[-1], labels[-1], last_fields)
        last_fields.append(fields[-1])
        alpha = _number(path, lineno, fields[cols["alpha"]], "alpha")
        if alphas and not alpha > alphas[-1]:
            raise PolarFileError(
                path,
                lineno,
                f"alpha {alpha:g} does not increase (previous {alphas[-1]:g}): alpha must be strictly increasing",
            )
        alphas.append(alpha)
        for key, label in (("cl", "CL"), ("cd", "CD"), ("cm", "CM")):
            data[key].append(_number(path, lineno, fields[cols[key]], label))
        last_line = lineno
    if len(alphas) < 2:
        raise PolarFileError(
            path, last_line, f"{len(alphas)} data row(s) after the table header: need at least two angles"
        )
    bad = [i for i, v in enumerate(data["cd"]) if v < 0]
    if bad:
        raise PolarFileError(path, data_lines[bad[0]], f"negative drag coefficient CD = {data['cd'][bad[0]]:g}")
    name_m = _XFOIL_NAME.search(head_text)
    name = name_m.group(1) if name_m else path.stem
    ncrit = _XFOIL_NCRIT.search(head_text)
    shape = (1, 1, len(alphas))
    return PolarTable(
        name=name,
        alpha_deg=np.array(alphas),
        flap_deg=np.array([0.0]),
        reynolds=np.array([re_value]),
        cl=np.reshape(data["cl"], shape),
        cd=np.reshape(data["cd"], shape),
        cm=np.reshape(data["cm"], shape),
        source=f"XFOIL polar file {path} (Re {re_value:.4g}" + (f", Ncrit {ncrit.group(1)}" if ncrit else "") + ")",
    )


_CSV_REQUIRED = ("alpha_deg", "cl", "cd", "cm")
_CSV_OPTIONAL = ("flap_deg", "re", "confidence")


def _read_csv(path: Path, lines: list[str], reynolds: float | None, cut: int = 0) -> PolarTable:
    """A CSV polar; ``cut`` as for :func:`_read_xfoil`."""
    numbered = [
        (i, line) for i, line in enumerate(lines, start=1) if line.strip() and not line.lstrip().startswith("#")
    ]
    if not numbered:
        raise PolarFileError(path, 1, "empty file: only comments, no header or data")
    header_line, header_text = numbered[0]
    header = [h.strip() for h in next(csv.reader([header_text]))]
    lower = [h.lower() for h in header]
    missing = [c for c in _CSV_REQUIRED if c not in lower]
    if missing:
        tabs = " (the header is tab-separated: a CSV polar must be comma-separated)" if "\t" in header_text else ""
        raise PolarFileError(
            path,
            header_line,
            f"missing column(s) {', '.join(missing)} in the header (found {', '.join(header)}; "
            f"required {', '.join(_CSV_REQUIRED)}, optional flap_deg, Re, confidence){tabs}",
        )
    dup = sorted({h for h in lower if lower.count(h) > 1 and h in _CSV_REQUIRED + _CSV_OPTIONAL})
    if dup:
        raise PolarFileError(path, header_line, f"duplicate column(s) {', '.join(dup)} in the header")
    idx = {c: lower.index(c) for c in _CSV_REQUIRED + _CSV_OPTIONAL if c in lower}

    def bname(key: tuple[float, float]) -> str:
        return _block_name(key, has_flap="flap_deg" in idx, has_re="re" in idx)

    ignored = [h or f"(unnamed column {i + 1})" for i, h in enumerate(header) if h.lower() not in idx]
    if ignored:
        log.warning("%s: ignoring column(s) %s", path, ", ".join(ignored))
    if len(numbered) < 2:
        raise PolarFileError(path, header_line, "no data rows after the header")
    if reynolds is not None and not float(reynolds) > 0:
        raise ValueError(f"read_polar_file({path}): reynolds must be positive, got {reynolds}")
    default_re = float(reynolds) if reynolds is not None else math.nan
    blocks: dict[tuple[float, float], dict[str, Any]] = {}
    last_fields: list[str] = []
    for lineno, text in numbered[1:]:
        fields = [f.strip() for f in next(csv.reader([text]))]
        final = lineno == cut
        if len(fields) != len(header):
            hint = (
                " (a trailing comma?)"
                if len(fields) > len(header) and not any(fields[len(header) :])
                else " (the file ends inside this row: it is truncated)"
                if final
                else ""
            )
            raise PolarFileError(
                path, lineno, f"expected {len(header)} fields (as in the header), got {len(fields)}{hint}"
            )
        if final:
            _check_cut(path, lineno, fields[-1], header[-1], last_fields)
        last_fields.append(fields[-1])
        row = {c: _number(path, lineno, fields[i], header[i]) for c, i in idx.items()}
        if row["cd"] < 0:
            raise PolarFileError(path, lineno, f"negative drag coefficient cd = {row['cd']:g}")
        if "re" in row and not row["re"] > 0:
            raise PolarFileError(path, lineno, f"Re must be positive, got {row['re']:g}")
        if "confidence" in row and not 0.0 <= row["confidence"] <= 1.0:
            raise PolarFileError(path, lineno, f"confidence must be in [0, 1], got {row['confidence']:g}")
        key = (row.get("flap_deg", 0.0), row.get("re", 0.0))  # 0.0: no Re column (placeholder)
        block = blocks.setdefault(key, {"line": lineno, "alpha": [], "cl": [], "cd": [], "cm": [], "confidence": []})
        if block["alpha"] and not row["alpha_deg"] > block["alpha"][-1]:
            raise PolarFileError(
                path,
                lineno,
                f"alpha_deg {row['alpha_deg']:g} does not increase within the block {bname(key)} "
                f"(previous {block['alpha'][-1]:g}): alpha must be strictly increasing in each block",
            )
        block["alpha"].append(row["alpha_deg"])
        for c in ("cl", "cd", "cm"):
            block[c].append(row[c])
        block["confidence"].append(row.get("confidence", math.nan))
    flaps = sorted({k[0] for k in blocks})
    res = sorted({k[1] for k in blocks})
    for f in flaps:
        for r in res:
            if (f, r) not in blocks:
                raise PolarFileError(
                    path,
                    header_line,
                    f"incomplete grid: no rows for {bname((f, r))} (every flap_deg x Re "
                    f"combination must be present; flap_deg {flaps}, Re {res})",
                )
    ref_key, ref = next(iter(blocks.items()))
    for key, block in blocks.items():
        if block["alpha"] != ref["alpha"]:
            raise PolarFileError(
                path,
                block["line"],
                f"incomplete grid: block {bname(key)} has alpha_deg {_short(block['alpha'])}, "
                f"block {bname(ref_key)} (line {ref['line']}) has {_short(ref['alpha'])}; "
                "every block must have the same angles",
            )
    if len(ref["alpha"]) < 2:
        raise PolarFileError(path, ref["line"], "each block needs at least two angles")
    shape = (len(flaps), len(res), len(ref["alpha"]))

    def grid(c: str) -> np.ndarray:
        return np.array([[blocks[(f, r)][c] for r in res] for f in flaps], dtype=float).reshape(shape)

    conf = grid("confidence") if "confidence" in idx else None
    reynolds_out = np.array(res) if "re" in idx else np.array([default_re])
    return PolarTable(
        name=path.stem,
        alpha_deg=np.array(ref["alpha"]),
        flap_deg=np.array(flaps),
        reynolds=reynolds_out,
        cl=grid("cl"),
        cd=grid("cd"),
        cm=grid("cm"),
        confidence=conf,
        source=f"CSV polar file {path}",
    )


def _block_name(key: tuple[float, float], *, has_flap: bool = True, has_re: bool = True) -> str:
    parts = ([f"flap_deg={key[0]:g}"] if has_flap else []) + ([f"Re={key[1]:g}"] if has_re else [])
    return "(" + ", ".join(parts) + ")" if parts else "(the only block)"


def _short(values: list[float]) -> str:
    if len(values) <= 6:
        return "[" + ", ".join(f"{v:g}" for v in values) + "]"
    return f"[{values[0]:g}, {values[1]:g}, ..., {values[-1]:g}] ({len(values)} values)"
