"""Array backends: one namespace of math functions for NumPy arrays and one for CasADi symbols.

Every model in perchpipe (the stall model, the aircraft loads, the equations of motion) is
written once against a backend ``xp``: :data:`NUMPY` evaluates it on arrays (simulation, trim,
stability), :data:`CASADI` builds the same expressions from CasADi symbols (direct collocation).
The CasADi namespace is built on first use, so ``import perchpipe.backend`` does not import CasADi.
"""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import numpy as np

NUMPY = SimpleNamespace(
    name="numpy",
    sin=np.sin,
    cos=np.cos,
    tan=np.tan,
    atan=np.arctan,
    atan2=np.arctan2,
    hypot=np.hypot,
    sqrt=np.sqrt,
    abs=np.abs,
    where=np.where,
    exp=np.exp,
    fmin=np.minimum,
    fmax=np.maximum,
    radians=np.radians,
    degrees=np.degrees,
    stack=np.array,
)


def _casadi_backend() -> SimpleNamespace:
    import casadi as ca

    return SimpleNamespace(
        name="casadi",
        sin=ca.sin,
        cos=ca.cos,
        tan=ca.tan,
        atan=ca.atan,
        atan2=ca.atan2,
        hypot=lambda a, b: ca.sqrt(a**2 + b**2),
        sqrt=ca.sqrt,
        abs=ca.fabs,
        where=ca.if_else,
        exp=ca.exp,
        fmin=ca.fmin,
        fmax=ca.fmax,
        radians=lambda d: d / (180.0 / np.pi),
        degrees=lambda r: r * (180.0 / np.pi),
        stack=lambda items: ca.vertcat(*items),
    )


class _Lazy:
    """The CasADi backend, built on first attribute access."""

    _ns: SimpleNamespace | None = None

    def __getattr__(self, name: str) -> Any:
        if _Lazy._ns is None:
            _Lazy._ns = _casadi_backend()
        return getattr(_Lazy._ns, name)


CASADI = _Lazy()
