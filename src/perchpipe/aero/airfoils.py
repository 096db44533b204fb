"""Airfoil coordinates: Selig and Lednicer ``.dat`` files, and the UIUC database shipped with AeroSandbox.

The NeuralFoil polars (:mod:`perchpipe.aero.neuralfoil`) start from these coordinates. A
malformed ``.dat`` file raises :class:`CoordinateFileError` (``"<file>:<line>: <reason>"``).
"""

from __future__ import annotations

import hashlib
import math
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from perchpipe.aero.polar_files import InputFileError, read_input_text
from perchpipe.aero.polar_names import is_coordinate_path

__all__ = ["CoordinateFileError", "load_airfoil", "read_coordinates"]

PathLike = str | Path


class CoordinateFileError(InputFileError):
    """An airfoil coordinate file (``.dat``) that cannot be read: ``"<file>:<line>: <reason>"``."""


def read_coordinates(path: PathLike) -> tuple[str, np.ndarray]:
    """Read a ``.dat`` airfoil file: ``(name, coordinates (n, 2))`` in Selig order.

    Selig: a name line, then ``x y`` from the trailing edge over the upper surface to the leading
    edge and back over the lower surface. Lednicer: a name line, a line with the point counts of
    the upper and lower surfaces (e.g. ``61. 61.``), then both surfaces from the leading edge to
    the trailing edge (blank lines between them). A malformed file raises
    :class:`CoordinateFileError` naming the file and line.
    """
    path = Path(path)
    text = read_input_text(path, CoordinateFileError, "airfoil coordinate file")
    rows: list[tuple[int, float, float]] = []
    name = path.stem
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        fields = line.replace(",", " ").split()
        try:
            values = [float(v) for v in fields]
        except ValueError:
            values = None
        if values is None or len(values) != 2:
            if not rows and lineno == _first_content_line(text):
                name = line  # the name line
                continue
            raise CoordinateFileError(path, lineno, f"expected two numbers 'x y', got {line!r}")
        if not all(math.isfinite(v) for v in values):
            raise CoordinateFileError(path, lineno, f"non-finite coordinate in {line!r}")
        rows.append((lineno, values[0], values[1]))
    if not rows:
        raise CoordinateFileError(path, 1, "no coordinates in the file")
    first_line, c0, c1 = rows[0]
    if c0 > 1.5 and c1 > 1.5:  # Lednicer: point counts
        if c0 != int(c0) or c1 != int(c1):
            raise CoordinateFileError(
                path, first_line, f"Lednicer point counts must be whole numbers, got {c0:g}, {c1:g}"
            )
        n_up, n_lo = int(c0), int(c1)
        pts = rows[1:]
        if len(pts) != n_up + n_lo:
            where = pts[-1][0] if pts else first_line
            raise CoordinateFileError(
                path,
                where,
                f"Lednicer header (line {first_line}) announces {n_up} + {n_lo} points, the file has {len(pts)}",
            )
        upper = np.array([(x, y) for _, x, y in pts[:n_up]])
        lower = np.array([(x, y) for _, x, y in pts[n_up:]])
        if np.allclose(upper[0], lower[0]):
            lower = lower[1:]
        coords = np.concatenate([upper[::-1], lower])
    else:
        coords = np.array([(x, y) for _, x, y in rows])
    if len(coords) < 6:
        raise CoordinateFileError(path, rows[-1][0], f"only {len(coords)} points: too few for an airfoil")
    return name, coords


def _first_content_line(text: str) -> int:
    for lineno, raw in enumerate(text.splitlines(), start=1):
        if raw.strip() and not raw.strip().startswith("#"):
            return lineno
    return 1


def load_airfoil(name: str) -> tuple[Any, str]:
    """``(aerosandbox.Airfoil, description)`` for a UIUC/NACA name or a ``.dat`` file path."""
    import aerosandbox as asb

    if is_coordinate_path(name):
        title, coords = read_coordinates(name)
        digest = hashlib.sha256(Path(name).read_bytes()).hexdigest()[:16]
        return asb.Airfoil(name=title, coordinates=coords), f"file {name} ({title}; sha256 {digest})"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        airfoil = asb.Airfoil(name)
    if airfoil.coordinates is None:
        raise ValueError(
            f"airfoil {name!r}: not in the UIUC airfoil database shipped with aerosandbox "
            f"{asb.__version__} and not a NACA 4-digit name; give a name from "
            f"aerosandbox/geometry/airfoil/airfoil_database (without .dat) or a path to a .dat file"
        )
    return airfoil, f"aerosandbox {asb.__version__} airfoil {name!r} ({len(airfoil.coordinates)} points)"
