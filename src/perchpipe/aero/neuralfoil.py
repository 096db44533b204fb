"""NeuralFoil section polars of an airfoil, with trailing-edge flaps (Ch. 2: the section polars).

:func:`neuralfoil_polar` runs NeuralFoil (its weights ship in the wheel; no network) on the
coordinates :func:`perchpipe.aero.airfoils.load_airfoil` gives, once per flap deflection, over a
(Re, alpha) grid, and returns a :class:`perchpipe.aero.polars.PolarTable` whose ``confidence`` is
NeuralFoil's ``analysis_confidence``.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

from perchpipe.aero.airfoils import load_airfoil
from perchpipe.aero.polar_names import is_coordinate_path
from perchpipe.aero.polars import PolarTable

__all__ = ["neuralfoil_polar", "package_version"]


def _increasing(values: Iterable[float], name: str) -> np.ndarray:
    arr = np.asarray(list(values) if not isinstance(values, np.ndarray) else values, dtype=float).reshape(-1)
    if arr.size == 0 or not np.all(np.isfinite(arr)) or (arr.size > 1 and not np.all(np.diff(arr) > 0)):
        raise ValueError(f"{name} must be a non-empty, strictly increasing list of numbers, got {arr.tolist()}")
    return arr


def neuralfoil_polar(
    airfoil: str,
    *,
    alpha_deg: Sequence[float] | np.ndarray,
    flap_deg: Sequence[float] | np.ndarray,
    reynolds: Sequence[float] | np.ndarray,
    hinge_x_over_c: float = 0.75,
    model_size: str = "large",
    n_crit: float = 9.0,
) -> PolarTable:
    """NeuralFoil polar of ``airfoil`` (UIUC/NACA name or ``.dat`` path) on the given grid.

    Each flap deflection (deg, positive trailing edge down) is a trailing-edge control surface
    hinged at ``hinge_x_over_c`` (``asb.Airfoil.add_control_surface``, applied for 0° too so
    every flap has the same paneling); alpha is measured from the undeflected chord line. One
    NeuralFoil call per flap value, vectorised over the (Re, alpha) grid; its
    ``analysis_confidence`` is kept as ``confidence``. Free transition (``n_crit``).
    """
    import neuralfoil as nf

    alpha = _increasing(alpha_deg, "alpha_deg")
    flaps = _increasing(flap_deg, "flap_deg")
    res = _increasing(reynolds, "reynolds")
    if not np.all(res > 0):
        raise ValueError(f"reynolds must be positive, got {res.tolist()}")
    if not 0.0 < float(hinge_x_over_c) < 1.0:
        raise ValueError(f"hinge_x_over_c must be in (0, 1), got {hinge_x_over_c}")
    base, description = load_airfoil(airfoil)
    re_grid, a_grid = np.meshgrid(res, alpha, indexing="ij")  # (nr, na)
    shape = (flaps.size, res.size, alpha.size)
    out = {k: np.empty(shape) for k in ("CL", "CD", "CM", "analysis_confidence")}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        for i, delta in enumerate(flaps):
            deflected = base.add_control_surface(deflection=float(delta), hinge_point_x=float(hinge_x_over_c))
            aero = nf.get_aero_from_airfoil(
                deflected,
                alpha=a_grid.ravel(),
                Re=re_grid.ravel(),
                n_crit=float(n_crit),
                model_size=model_size,
            )
            for key in out:
                out[key][i] = np.asarray(aero[key], dtype=float).reshape(re_grid.shape)
    source = (
        f"neuralfoil {package_version('neuralfoil')} (model_size {model_size}, n_crit {float(n_crit):g}, "
        f"hinge x/c {float(hinge_x_over_c):g}) on {description}"
    )
    return PolarTable(
        name=Path(airfoil).stem if is_coordinate_path(airfoil) else airfoil,
        alpha_deg=alpha,
        flap_deg=flaps,
        reynolds=res,
        cl=out["CL"],
        cd=out["CD"],
        cm=out["CM"],
        confidence=out["analysis_confidence"],
        source=source,
    )


def package_version(dist: str) -> str:
    """Installed version of distribution ``dist`` ("unknown" if it is not installed), recorded with the polar."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version(dist)
    except PackageNotFoundError:
        return "unknown"
