"""Stage ``wing_study``: one product of the Chapter 1 gull-wing study, written as a Parquet artifact.

:func:`settings` turns ``config["wing_study"]`` into a
:class:`perchpipe.aero.wingstudy.WingStudySettings` once; :func:`run` computes one product of
:data:`perchpipe.aero.wingstudy.PRODUCTS` and writes ``results/wing_study/{product}.parquet``.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Mapping
from typing import Any

import pandas as pd

from perchpipe.aero.wingstudy import (
    PRODUCTS,
    PUBLISHED_CP_SHIFT_ROOT_CHORD,
    REPRODUCED_REL_TOL,
    WingStudySettings,
)
from perchpipe.tools.io import configure_job_log, write_parquet

__all__ = ["run", "settings"]


#: How each key of the ``wing_study`` slice becomes its typed value.
_CONVERT: dict[str, Callable[[Any], Any]] = {
    "span_m": float,
    "aspect_ratio": float,
    "alpha_deg": float,
    "rho_kgpm3": float,
    "speed_mps": float,
    "m": int,
    "M": int,
    "table_a": lambda v: tuple(float(a) for a in v),
    "sweep_a": lambda v: (float(v["start"]), float(v["stop"]), int(v["num"])),
    "distribution_a": lambda v: tuple(float(a) for a in v),
    "twist_max_deg": float,
}


def settings(cfg: Mapping[str, Any]) -> WingStudySettings:
    """The typed settings of a ``wing_study`` config slice (validated, defaults filled in).

    A product's job sees only the keys it uses; the others stay None.
    """
    unknown = sorted(set(cfg) - set(_CONVERT))
    if unknown:
        raise ValueError(f"wing_study: unknown key(s) {unknown}")
    return WingStudySettings(**{key: _CONVERT[key](value) for key, value in cfg.items()})


def run(*, product: str, cfg: Mapping[str, Any], output: str, log: str | None = None) -> pd.DataFrame:
    """Compute one wing-study ``product`` from its config slice and write it to ``output``."""
    if product not in PRODUCTS:
        raise ValueError(f"unknown wing-study product {product!r}; expected one of {sorted(PRODUCTS)}")
    configure_job_log(log)
    df = PRODUCTS[product](settings(cfg))
    extra: dict[str, Any] = {"units": "SI; angles in degrees where the column says _deg"}
    if product == "table_1_1":
        extra["published_source"] = "Wickenheiser dissertation, Table 1.1"
        extra["reproduced_rel_tol"] = REPRODUCED_REL_TOL
    if product == "cp_shift":
        extra["published_cp_shift_root_chords"] = PUBLISHED_CP_SHIFT_ROOT_CHORD
        extra["published_cp_shift_note"] = "text claims 18 % of root chord with 5° twist (Fig. 1.9); not reproduced"
    write_parquet(df, output, artifact=f"wing_study/{product}", config_slice=cfg, extra=extra)
    logging.getLogger("perchpipe.aero.wingstudy").info("wrote %s: %d rows", output, len(df))
    return df
