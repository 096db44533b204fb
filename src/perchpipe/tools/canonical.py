"""Canonical form of config slices: what a job receives as ``params`` and an artifact records.

Standard library only: the Snakefile builds every job's ``params.cfg`` with it at parse time.
Two slices that differ only in how a value was spelled (``4`` or ``4.0``, key order) have the same
canonical form, so Snakemake reruns a job only when a value it uses really changed.
"""

from __future__ import annotations

import json
import math
import numbers
import sys
from collections.abc import Mapping
from typing import Any

__all__ = ["canonical", "canonical_json", "json_data"]


def canonical(obj: Any) -> Any:
    """Return the canonical JSON-able form of a config slice.

    * mappings become plain dicts with their keys sorted (recursively); keys must be strings;
    * lists and tuples become lists;
    * every real number except ``bool`` becomes a ``float`` (so ``1`` and ``1.0`` are equal,
      and a value's type does not depend on how it was spelled in YAML); NaN and infinities are
      rejected because JSON cannot hold them;
    * ``str``, ``bool`` and ``None`` are kept (a NumPy bool becomes a ``bool``).

    Anything else raises ``TypeError``: a config slice is data, not objects.
    """
    return _data(obj, "config")


def json_data(obj: Any, where: str = "extra") -> Any:
    """JSON-able form of free-form metadata (an artifact's ``extra``): like :func:`canonical`, but
    integers stay integers; NumPy scalars become Python numbers."""
    return _data(obj, where, floats=False)


def _numpy_scalar(obj: Any) -> bool:
    """A NumPy scalar, checked without importing NumPy: if it was never imported, none can exist."""
    numpy = sys.modules.get("numpy")
    return numpy is not None and isinstance(obj, numpy.generic)


def _data(obj: Any, where: str, *, floats: bool = True) -> Any:
    """The walk of :func:`canonical` (``floats``: every real number a float) and :func:`json_data`."""
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if _numpy_scalar(obj):  # a numpy.bool_ stays a bool, not the number 0.0 or 1.0
        return _data(obj.item(), where, floats=floats)
    if isinstance(obj, numbers.Integral) and not floats:
        return int(obj)
    if isinstance(obj, numbers.Real):
        value = float(obj)
        if not math.isfinite(value):
            raise ValueError(f"{where}: non-finite number {obj!r} has no JSON form")
        return value
    if isinstance(obj, Mapping):
        out: dict[str, Any] = {}
        for key in obj:
            if not isinstance(key, str):
                raise TypeError(f"{where}: mapping key {key!r} is not a string")
            out[key] = _data(obj[key], f"{where}.{key}", floats=floats)
        return {key: out[key] for key in sorted(out)}
    if isinstance(obj, (list, tuple)):
        return [_data(item, f"{where}[{i}]", floats=floats) for i, item in enumerate(obj)]
    raise TypeError(f"{where}: value {obj!r} of type {type(obj).__name__} is not JSON data")


def canonical_json(obj: Any) -> str:
    """Canonical JSON text of ``obj``: :func:`canonical` form, sorted keys, no whitespace."""
    return json.dumps(canonical(obj), sort_keys=True, separators=(",", ":"), allow_nan=False)
