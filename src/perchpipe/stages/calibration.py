"""Stage ``calibration``: the stand-in's assumed parameters fitted to the published Chapter 2 behaviour (issue 18).

:func:`run` reads the aero tables and the target table, builds the stages' own settings (trim,
stability, simulation) so the calibration trims, linearises and flies as they do, fits
``config["calibration"]["parameters"]`` (:func:`perchpipe.calibration.fit.fit`) and writes
``results/calibration/parameters.parquet`` (one row per parameter) and
``results/calibration/targets.parquet`` (one row per target: published, uncalibrated,
calibrated). With ``calibration.enabled: false`` it writes the same two artifacts with
fitted = initial, so the downstream wiring is the same either way and the report still shows
where the uncalibrated aircraft stands. :func:`calibrated_aircraft` is how the downstream stages
(trim, stability, simulate, trajectory) get the aircraft they use. The run's timings go to the
log only (the artifacts stay byte-identical on a rerun).
"""

from __future__ import annotations

import dataclasses
import logging
import math
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from perchpipe.aircraft.airframe import wing_from_mapping, wing_planform
from perchpipe.calibration.evaluate import Evaluator
from perchpipe.calibration.fit import FitResult, FitSettings, fit
from perchpipe.calibration.keys import FITTABLE, apply, get
from perchpipe.calibration.targets import read_targets, verdict
from perchpipe.stages.aero import read_database
from perchpipe.tools.io import configure_job_log, read_parquet, write_parquet

__all__ = ["calibrated_aircraft", "parameters_frame", "run", "targets_frame"]

_log = logging.getLogger("perchpipe.calibration")


def _radius_of_gyration(evaluation: Any, mass_kg: float) -> tuple[float, float]:
    """(whole-aircraft I_y kg m^2, r_y = sqrt(I_y/m) m) in the sweep's configuration (the nominal boom),
    as the evaluated model has it (body c.g. placed for its static margin)."""
    plants = evaluation.frames.plants
    rows = plants[plants["source"] == "sweep"]
    if rows.empty:
        return math.nan, math.nan
    iy = float(rows["Iy_kgm2"].iloc[0])
    return iy, math.sqrt(iy / mass_kg)


def _oswald(evaluation: Any, aspect_ratio: float) -> tuple[float, float]:
    """(C_D0, Oswald factor e) of the parabola C_D = C_D0 + C_L²/(π e AR) fitted by least squares
    to the trimmed sweep at the nominal flaperon over α 0-8°: the whole aircraft's polar."""
    sw = evaluation.frames.sweep
    g = sw[(sw["status"] == "trimmed") & sw["alpha_deg"].between(0.0, 8.0)]
    g = g[np.isclose(g["flaperon_deg"].astype(float), evaluation.frames.nominal_flaperon_deg)]
    if len(g) < 3:
        return math.nan, math.nan
    k, cd0 = np.polyfit(g["CL"].astype(float) ** 2, g["CD"].astype(float), 1)
    return float(cd0), float(1.0 / (np.pi * aspect_ratio * k))


def _note(result: FitResult, key: str, mass_kg: float, aspect_ratio: float = math.nan) -> str:
    """What a fitted value means physically, where the key alone does not say (the pitch inertia,
    the drag terms' whole-aircraft polar)."""
    if key in ("parasite_drag_coefficient", "lift_dependent_drag_factor"):
        (c0, e0), (c1, e1) = (_oswald(e, aspect_ratio) for e in (result.uncalibrated, result.calibrated))
        return f"trimmed polar C_D0 {c0:.4f} -> {c1:.4f}, Oswald factor e {e0:.2f} -> {e1:.2f} (AR {aspect_ratio:.2f})"
    if key != "mass.body_iy_kgm2":
        return ""
    (i0, r0), (i1, r1) = (_radius_of_gyration(e, mass_kg) for e in (result.uncalibrated, result.calibrated))
    return (
        f"whole-aircraft I_y {i0:.3f} -> {i1:.3f} kg m^2 at the nominal boom, r_y = sqrt(I_y/m) {r0:.3f} -> {r1:.3f} m"
    )


def parameters_frame(result: FitResult, aircraft: Mapping[str, Any]) -> pd.DataFrame:
    """One row per fitted parameter: key, unit, initial, fitted, bounds, which bound it sits on, typical range."""
    rows = []
    wing = aircraft["wing"]
    planform = wing_planform(wing_from_mapping(wing))
    aspect_ratio = float(wing["span_m"]) ** 2 / planform.area
    for p, x0, x, side in zip(result.parameters, result.initial, result.fitted, result.at_bound):
        unit, typical = FITTABLE[p.key]
        rows.append(
            {
                "key": p.key,
                "unit": unit,
                "initial": x0,
                "fitted": x,
                "lower": p.lower,
                "upper": p.upper,
                "at_bound": side,
                "typical": typical,
                "note": _note(result, p.key, float(aircraft["mass_kg"]), aspect_ratio),
            }
        )
    columns = ["key", "unit", "initial", "fitted", "lower", "upper", "at_bound", "typical", "note"]
    return pd.DataFrame(rows, columns=columns)


def targets_frame(result: FitResult, targets: Any) -> pd.DataFrame:
    """One row per target: the table's columns, the uncalibrated and calibrated metric, verdict and evidence."""
    rows = []
    for t in targets:
        before, after = result.uncalibrated.metrics[t.id], result.calibrated.metrics[t.id]
        rows.append(
            {
                "id": t.id,
                "kind": t.kind,
                "metric": t.metric,
                "condition": t.condition,
                "unit": t.unit,
                "published": t.published,
                "published_min": t.published_min,
                "published_max": t.published_max,
                "sigma": t.sigma,
                "uncalibrated": before.value,
                "calibrated": after.value,
                "uncalibrated_verdict": verdict(t, before),
                "calibrated_verdict": verdict(t, after),
                "uncalibrated_evidence": before.text,
                "calibrated_evidence": after.text,
                "description": t.description,
                "source": t.source,
                "ocr_lines": t.ocr_lines,
            }
        )
    return pd.DataFrame(rows)


def run(
    *,
    cfg: Mapping[str, Any],
    aircraft: Mapping[str, Any],
    wingbody: str,
    tail: str,
    targets: str,
    outputs: Mapping[str, str],
    log: str | None = None,
    threads: int = 1,
) -> FitResult:
    """Rule ``calibration``: writes ``outputs['parameters']`` and ``outputs['targets']``; the local
    fits of the multi-start run ``threads`` at a time.

    ``cfg`` holds the ``calibration``, ``trim``, ``stability`` and ``simulation`` sections."""
    # the stages' settings, imported here: those stages import calibrated_aircraft from this module
    from perchpipe.stages.simulate import SimulationSettings
    from perchpipe.stages.stability import StabilitySettings
    from perchpipe.stages.trim import settings as trim_settings

    configure_job_log(log)
    settings = dataclasses.replace(FitSettings.from_config(cfg["calibration"]), workers=max(1, int(threads)))
    table = read_targets(targets)
    evaluator = Evaluator(
        aircraft,
        read_database(wingbody, tail),
        table,
        trim=trim_settings(cfg["trim"]),
        stability=StabilitySettings.from_config(cfg["stability"]),
        simulation=SimulationSettings.from_config(cfg["simulation"]),
    )
    result = fit(evaluator, settings)
    params = parameters_frame(result, aircraft)
    tf = targets_frame(result, table)
    for row in params.itertuples():
        where = f"on its {row.at_bound} bound" if row.at_bound else "inside its bounds"
        _log.info(
            "%s: %.6g -> %.6g in [%g, %g], %s; %s",
            row.key,
            row.initial,
            row.fitted,
            row.lower,
            row.upper,
            where,
            row.note,
        )
    for row in tf.itertuples():
        before, after = (
            f"{row.uncalibrated:.4g} ({row.uncalibrated_verdict})",
            f"{row.calibrated:.4g} ({row.calibrated_verdict})",
        )
        _log.info(
            "%s (%s): published %s, uncalibrated %s, calibrated %s", row.id, row.kind, row.published, before, after
        )
    _log.info(
        "calibration: %d evaluations, %.2f s each, fit %.1f s",
        result.evaluations,
        result.seconds_per_evaluation,
        result.fit_seconds,
    )
    extra = {
        "enabled": settings.enabled,
        "status": result.status,
        "message": result.message,
        "nfev": result.nfev,
        "evaluations": result.evaluations,
        "cost_initial": result.cost_initial,
        "cost": result.cost,
        "fitted": {p.key: x for p, x in zip(result.parameters, result.fitted)},
        "keys": [p.key for p in result.parameters],
        "local_optima": list(result.local_optima),  # every start's local optimum (the best is the fit)
    }
    slice_ = {**cfg, "aircraft": aircraft}
    write_parquet(params, outputs["parameters"], artifact="calibration/parameters", config_slice=slice_, extra=extra)
    write_parquet(tf, outputs["targets"], artifact="calibration/targets", config_slice=slice_, extra=extra)
    return result


def calibrated_aircraft(aircraft: Mapping[str, Any], parameters_path: str | None) -> dict[str, Any]:
    """The aircraft-file mapping with the fitted values of ``parameters_path`` applied (``None``: the
    file's own values, for a stage run without the calibration artifact).

    Raises ValueError if the artifact was fitted from another aircraft (an initial value that is
    not the file's), so a stale calibration is never applied to a changed aircraft."""
    if parameters_path is None:
        return dict(aircraft)
    frame, _ = read_parquet(parameters_path, expected="calibration/parameters")
    stale = [
        f"{r.key} (fitted from {r.initial!r}, the file has {get(aircraft, r.key)!r})"
        for r in frame.itertuples()
        if not math.isclose(float(get(aircraft, r.key)), float(r.initial), rel_tol=0.0, abs_tol=0.0)
    ]
    if stale:
        raise ValueError(f"{parameters_path}: calibrated from another aircraft: {'; '.join(stale)}")
    return apply(aircraft, dict(zip(frame["key"], frame["fitted"].astype(float))))
