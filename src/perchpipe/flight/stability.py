"""Linear longitudinal stability of the ARES-C at its trim points, (2.17).

At each trim point (``perchpipe.flight.trim``):

1. :func:`stability_derivatives`: the nondimensional derivatives of the loads model
   (:func:`perchpipe.aircraft.loads.loads`) by central finite differences, C_Lα, C_Dα, C_mα, C_Lq, C_mq,
   C_Lα̇, C_mα̇, C_Lδe, C_Dδe, C_mδe and the speed derivatives C_Xu = V ∂C_X/∂V (zero while the
   database is frozen at one Reynolds number). Rates are nondimensionalised with c̄/(2V). Beside
   them, the Datcom tail-volume values (Ch. 2 §5) with the boom-dependent arm l_t = x_tail − x_cg.
2. :func:`plant`: (2.17) in stability axes, state [Δu, Δα, q, Δθ] (Δu the speed perturbation),
   input δe, from Nelson's dimensional derivatives, thrust fixed (∂T/∂u = 0). Θ0 in (2.17) is the
   pitch of the *stability* x axis, i.e. the flight-path angle γ0 (0 in level trim), not the body
   attitude θ0 = α0 + γ0: differentiating the body-axis EOM gives ∂V̇/∂θ = −g cos(θ0 − α0).
3. :func:`modes`: eigenvalues labelled ``short_period`` / ``phugoid`` (two complex pairs: the faster
   is the short period; a lone pair is named by its eigenvector: α-dominated, |Δα| > |Δu|/V, for
   the short period, a speed–pitch exchange for the phugoid) or ``real_fast`` / ``real_slow``
   (``real_1`` … ``real_4`` when all four are real), with ω_n, ζ, period and time to half or
   double amplitude, and the ``family`` (short period or phugoid) each real root belongs to.
4. :func:`eom_jacobian` / :func:`plant_check`: the plant against a numerical Jacobian of the
   nonlinear EOM (:func:`perchpipe.flight.dynamics.body_rhs`), stored with every plant.

The ``stability`` stage (:mod:`perchpipe.stages.stability`) runs :func:`analyse` over both trim artifacts.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from perchpipe.aircraft import airframe as ac_mod
from perchpipe.aircraft.loads import AircraftModel, Controls, loads
from perchpipe.flight.dynamics import body_rhs, body_state

FloatArray = NDArray[np.float64]

STATE = ("u", "alpha", "q", "theta")
TRIMMED = "trimmed"
DEFAULT_STEP_DEG = 0.01
DEFAULT_SPEED_STEP = 0.01
# The nondimensional derivatives, in the column order of plants.parquet.
DERIVATIVES = (
    "CL",
    "CD",
    "Cm",
    "CL_alpha",
    "CD_alpha",
    "Cm_alpha",
    "CL_q",
    "Cm_q",
    "CL_alphadot",
    "Cm_alphadot",
    "CL_de",
    "CD_de",
    "Cm_de",
    "CL_u",
    "CD_u",
    "Cm_u",
)
DATCOM = (
    "CL_q_datcom",
    "Cm_q_datcom",
    "CL_alphadot_datcom",
    "Cm_alphadot_datcom",
    "deps_dalpha_datcom",
    "deps_dalpha_db",
    "CL_alpha_wing",
    "CL_alpha_tail",
    "tail_volume",
    "tail_arm_m",
    "x_w_m",
)
DIMENSIONAL = (
    "X_u",
    "X_alpha",
    "Z_u",
    "Z_alpha",
    "Z_alphadot",
    "Z_q",
    "M_u",
    "M_alpha",
    "M_alphadot",
    "M_q",
    "X_de",
    "Z_de",
    "M_de",
)
EIGEN_COLUMNS = ("mode", "family", "real_per_s", "imag_radps", "wn_radps", "zeta", "period_s", "t_half_s", "t_double_s")


def controls_of(trim_row: Mapping[str, Any]) -> Controls:
    """The trimmed controls and morph state of a trim row (degrees in the row)."""
    return Controls(
        elevator_rad=np.radians(float(trim_row["elevator_deg"])),
        flaperon_rad=np.radians(float(trim_row["flaperon_deg"])),
        incidence_rad=np.radians(float(trim_row["incidence_deg"])),
        boom_rad=np.radians(float(trim_row["boom_deg"])),
        tail_incidence_rad=np.radians(float(trim_row["tail_incidence_deg"])),
        thrust_N=float(trim_row["thrust_N"]),
    )


def _gamma(trim_row: Mapping[str, Any]) -> float:
    return np.radians(float(trim_row.get("gamma_deg", 0.0)))


def stability_derivatives(
    model: AircraftModel,
    trim_row: Mapping[str, Any],
    *,
    step_deg: float = DEFAULT_STEP_DEG,
    speed_step: float = DEFAULT_SPEED_STEP,
) -> dict[str, float]:
    """Nondimensional derivatives at a trim point (per rad; rates per c̄/(2V)) and Datcom values.

    Central differences of :func:`perchpipe.aircraft.loads.loads`: α and δe by ±``step_deg``; q and α̇
    by steps that move the tail's angle of attack by ``step_deg`` (q l_t/V); V by ±``speed_step``
    V. The database is piecewise linear: a step well below its grid spacing gives the local
    slope (the mean of the two neighbouring slopes exactly at a node), so the plant is the
    linearisation of the nonlinear model, as a numerical Jacobian of the EOM sees it; larger
    steps average the slopes over the grid (measured: docs/decisions.md).
    """
    ac, f = model.aircraft, model.f
    V, alpha = float(trim_row["V_mps"]), np.radians(float(trim_row["alpha_deg"]))
    c = controls_of(trim_row)
    mp = model.mass(c.boom_rad)
    x_t, _ = ac_mod.tail_position(ac.tail, c.boom_rad)
    arm = float(x_t - mp.x_cg_m)
    mac = model.mac
    h = np.radians(step_deg)
    dq = h * V / abs(arm)  # rad/s: moves α_t by h
    dad = dq
    dV = speed_step * V
    # One vectorised call: base, ±V, ±α, ±q, ±α̇.
    Vs = np.array([V, V + dV, V - dV, V, V, V, V, V, V])
    As = np.array([alpha, alpha, alpha, alpha + h, alpha - h, alpha, alpha, alpha, alpha])
    Qs = np.array([0.0, 0.0, 0.0, 0.0, 0.0, dq, -dq, 0.0, 0.0])
    ADs = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, dad, -dad])
    ld = loads(model, Vs, As, Qs, ADs, c)
    coef = {
        "CL": np.asarray(ld.CL, dtype=float),
        "CD": np.asarray(ld.CD, dtype=float),
        "Cm": np.asarray(ld.CM, dtype=float),
    }
    up = loads(model, V, alpha, 0.0, 0.0, c.with_(elevator_rad=c.elevator_rad + h))
    dn = loads(model, V, alpha, 0.0, 0.0, c.with_(elevator_rad=c.elevator_rad - h))
    rate = mac / (2.0 * V)  # q̂ = q c̄/(2V)
    out: dict[str, float] = {}
    for k, v in coef.items():
        out[k] = float(v[0])
        out[f"{k}_u"] = float((v[1] - v[2]) / (2.0 * speed_step))  # V ∂C/∂V
        out[f"{k}_alpha"] = float((v[3] - v[4]) / (2.0 * h))
        out[f"{k}_q"] = float((v[5] - v[6]) / (2.0 * dq * rate))
        out[f"{k}_alphadot"] = float((v[7] - v[8]) / (2.0 * dad * rate))
    for k, attr in (("CL", "CL"), ("CD", "CD"), ("Cm", "CM")):
        out[f"{k}_de"] = float((np.asarray(getattr(up, attr)) - np.asarray(getattr(dn, attr))) / (2.0 * h))
    out = {k: out[k] for k in DERIVATIVES} | {"CD_q": out["CD_q"], "CD_alphadot": out["CD_alphadot"]}

    # Datcom tail-volume relations (Ch. 2 §5), slopes read from the database at this point.
    a_deg = float(trim_row["alpha_deg"])
    inc, flap, boom = (float(trim_row[k]) for k in ("incidence_deg", "flaperon_deg", "boom_deg"))
    dh = np.degrees(h)
    a_w = float(f["wb_CL"](a_deg + dh, inc, flap, boom) - f["wb_CL"](a_deg - dh, inc, flap, boom)) / (2.0 * h)
    at_deg = float(np.degrees(ld.alpha_tail_rad[0]))
    de_deg = float(trim_row["elevator_deg"])
    a_t = float(f["tail_CL"](at_deg + dh, de_deg) - f["tail_CL"](at_deg - dh, de_deg)) / (2.0 * h)
    deps_db = float(
        f["wb_downwash_tail_deg"](a_deg + dh, inc, flap, boom) - f["wb_downwash_tail_deg"](a_deg - dh, inc, flap, boom)
    ) / (2.0 * dh)
    aspect = ac_mod.wing_planform(ac.wing).aspect_ratio
    deps = 2.0 * a_w / (np.pi * aspect)
    eta = ac.tail.efficiency
    V_H = ac.tail.area_m2 * arm / (model.S * mac)
    x_w = ac.wing.quarter_chord_x_m - float(mp.x_cg_m)  # wing a.c. aft of the c.g.
    tail_term = 2.0 * eta * V_H * a_t
    out |= {
        "CL_q_datcom": tail_term + (0.5 + 2.0 * x_w / mac) * a_w,
        "Cm_q_datcom": -tail_term * arm / mac * 1.1,
        "CL_alphadot_datcom": tail_term * deps,
        "Cm_alphadot_datcom": -tail_term * arm / mac * deps,
        "deps_dalpha_datcom": deps,
        "deps_dalpha_db": deps_db,
        "CL_alpha_wing": a_w,
        "CL_alpha_tail": a_t,
        "tail_volume": V_H,
        "tail_arm_m": arm,
        "x_w_m": x_w,
    }
    return out


def dimensional_derivatives(
    model: AircraftModel,
    trim_row: Mapping[str, Any],
    derivs: Mapping[str, float] | None = None,
    **kw: float,
) -> dict[str, float]:
    """Nelson's dimensional derivatives (Ch. 2 §5 list; X, Z per unit mass, M per I_y), thrust fixed."""
    d = derivs if derivs is not None else stability_derivatives(model, trim_row, **kw)
    V = float(trim_row["V_mps"])
    m = model.aircraft.mass_kg
    Iy = float(model.mass(np.radians(float(trim_row["boom_deg"]))).Iy_kgm2)
    QS = 0.5 * model.rho_kgpm3 * V**2 * model.S
    c = model.mac
    k = c / (2.0 * V)
    return {
        "X_u": -(d["CD_u"] + 2.0 * d["CD"]) * QS / (m * V),  # + (∂T/∂u)/m = 0
        "X_alpha": (d["CL"] - d["CD_alpha"]) * QS / m,
        "Z_u": -(d["CL_u"] + 2.0 * d["CL"]) * QS / (m * V),
        "Z_alpha": -(d["CL_alpha"] + d["CD"]) * QS / m,
        "Z_alphadot": -d["CL_alphadot"] * k * QS / m,
        "Z_q": -d["CL_q"] * k * QS / m,
        "M_u": d["Cm_u"] * QS * c / (V * Iy),
        "M_alpha": d["Cm_alpha"] * QS * c / Iy,
        "M_alphadot": d["Cm_alphadot"] * k * QS * c / Iy,
        "M_q": d["Cm_q"] * k * QS * c / Iy,
        "X_de": -d["CD_de"] * QS / m,
        "Z_de": -d["CL_de"] * QS / m,
        "M_de": d["Cm_de"] * QS * c / Iy,
    }


def plant_from_dimensional(
    D: Mapping[str, float], V: float, gamma_rad: float, g: float
) -> tuple[FloatArray, FloatArray]:
    """(2.17): (A, B) in [Δu, Δα, q, Δθ] from the dimensional derivatives; Θ0 = γ0 (stability axes)."""
    den = V - D["Z_alphadot"]
    cg, sg = g * np.cos(gamma_rad), g * np.sin(gamma_rad)
    Mad = D["M_alphadot"]
    A = np.array(
        [
            [D["X_u"], D["X_alpha"], 0.0, -cg],
            [D["Z_u"] / den, D["Z_alpha"] / den, (V + D["Z_q"]) / den, -sg / den],
            [
                D["M_u"] + Mad * D["Z_u"] / den,
                D["M_alpha"] + Mad * D["Z_alpha"] / den,
                D["M_q"] + Mad * (V + D["Z_q"]) / den,
                -Mad * sg / den,
            ],
            [0.0, 0.0, 1.0, 0.0],
        ]
    )
    B = np.array([D["X_de"], D["Z_de"] / den, D["M_de"] + Mad * D["Z_de"] / den, 0.0])
    return A, B


def plant(
    model: AircraftModel, trim_row: Mapping[str, Any], derivs: Mapping[str, float] | None = None, **kw: float
) -> tuple[FloatArray, FloatArray]:
    """(2.17) plant (A 4×4, B 4) at a trim point, state [Δu (m/s), Δα (rad), q (rad/s), Δθ (rad)], input δe (rad)."""
    D = dimensional_derivatives(model, trim_row, derivs, **kw)
    return plant_from_dimensional(D, float(trim_row["V_mps"]), _gamma(trim_row), model.aircraft.gravity_mps2)


def eom_jacobian(model: AircraftModel, trim_row: Mapping[str, Any], rel: float = 1e-5) -> FloatArray:
    """Numerical Jacobian of :func:`perchpipe.flight.dynamics.body_rhs` at the trim point, in (2.17)'s state.

    Central differences in [u, w, q, θ], transformed to [V, α, q, θ] with the kinematic Jacobian T
    of (V, α) = (√(u² + w²), atan(w/u)): at an equilibrium Δẏ = T J T⁻¹ Δy. A check on the plant
    (it keeps what (2.17) drops: X_q, X_α̇ and the exact α̇ coupling), stored beside it.
    """
    c = controls_of(trim_row)
    V, a = float(trim_row["V_mps"]), np.radians(float(trim_row["alpha_deg"]))
    x0 = body_state(V, a, 0.0, a + _gamma(trim_row))
    steps = np.array([rel * V, rel * V, rel * V, rel])
    J = np.empty((4, 4))
    for j in range(4):
        e = np.zeros(6)
        e[j] = steps[j]
        J[:, j] = (body_rhs(model, x0 + e, c)[:4] - body_rhs(model, x0 - e, c)[:4]) / (2.0 * steps[j])
    u, w = x0[0], x0[1]
    T = np.array([[u / V, w / V, 0, 0], [-w / V**2, u / V**2, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    return T @ J @ np.linalg.inv(T)


def plant_check(A: FloatArray, jacobian: FloatArray) -> tuple[float, float]:
    """(largest |A − J| over each row's largest |J| entry, largest |Δλ|/|λ| of nearest eigenvalues)."""
    scale = np.maximum(np.abs(jacobian).max(axis=1, keepdims=True), 1e-300)
    entry = float(np.max(np.abs(A - jacobian) / scale))
    la, lj = np.linalg.eigvals(A), list(np.linalg.eigvals(jacobian))
    worst = 0.0
    for x in la:
        k = int(np.argmin([abs(x - y) for y in lj]))
        worst = max(worst, float(abs(x - lj[k]) / max(abs(lj[k]), 1e-300)))
        lj.pop(k)
    return entry, worst


def _record(mode: str, family: str, lam: complex) -> dict[str, Any]:
    re, im = float(lam.real), float(lam.imag)
    wn = float(abs(lam))
    return {
        "mode": mode,
        "family": family,
        "real_per_s": re,
        "imag_radps": im,
        "wn_radps": wn,
        "zeta": -re / wn if wn > 0 else np.nan,
        "period_s": 2.0 * np.pi / abs(im) if im != 0.0 else np.nan,
        "t_half_s": np.log(2.0) / -re if re < 0 else np.nan,
        "t_double_s": np.log(2.0) / re if re > 0 else np.nan,
    }


def modes(A: FloatArray, *, V: float | None = None, imag_tol: float = 1e-9) -> list[dict[str, Any]]:
    """Eigenvalues of the (2.17) matrix ``A`` as records (one per eigenvalue; conjugates share a label).

    ``mode``: with two complex pairs the faster is ``short_period`` and the other ``phugoid``. A
    lone pair is the short period if its eigenvector is α-dominated, |Δα| > |Δu|/V (the phugoid
    is a speed–pitch exchange at nearly constant α; needs the trim speed ``V``), or without ``V``
    if it is faster than both real roots. Real roots are ``real_fast`` / ``real_slow`` (by |λ|), or
    ``real_1`` … ``real_4`` from the fastest when all four are real. ``family`` says which mode
    each root belongs to: a lone pair's real roots are the other mode split into two
    (non-oscillatory) roots, and of four real roots the two fastest are the short period's.
    """
    A = np.asarray(A, dtype=float)
    if not np.all(np.isfinite(A)):
        return _nan_records()
    lam, vec = np.linalg.eig(A)
    scale = max(1.0, float(np.max(np.abs(lam))))
    cplx = sorted((i for i in range(lam.size) if lam[i].imag > imag_tol * scale), key=lambda i: -abs(lam[i]))
    real = sorted((i for i in range(lam.size) if abs(lam[i].imag) <= imag_tol * scale), key=lambda i: -abs(lam[i]))
    if len(cplx) == 2:
        pair_names = ["short_period", "phugoid"]
        real_family = []
    elif len(cplx) == 1:
        v = vec[:, cplx[0]]
        if V is not None and np.isfinite(V) and V > 0:
            sp = abs(v[1]) > abs(v[0]) / V
        else:
            sp = abs(lam[cplx[0]]) > max(abs(lam[i]) for i in real)
        pair_names = ["short_period" if sp else "phugoid"]
        real_family = ["phugoid" if sp else "short_period"] * 2
    else:
        pair_names = []
        real_family = ["short_period", "short_period", "phugoid", "phugoid"][: len(real)]
    records: list[dict[str, Any]] = []
    for name, i in zip(pair_names, cplx):
        lam_i = complex(lam[i].real, abs(lam[i].imag))
        records += [_record(name, name, lam_i), _record(name, name, lam_i.conjugate())]
    rnames = {1: ["real"], 2: ["real_fast", "real_slow"]}.get(len(real), [f"real_{k}" for k in range(1, len(real) + 1)])
    for name, family, i in zip(rnames, real_family, real):
        records.append(_record(name, family, complex(lam[i].real, 0.0)))
    return records


def equivalent_second_order(records: list[Mapping[str, Any]], family: str) -> tuple[float, float]:
    """(ω_n, ζ) of the quadratic factor of a mode family's two roots: for a complex pair the usual
    values, for two real roots ω_n = √(λ1 λ2) and ζ = −(λ1 + λ2)/(2ω_n) ≥ 1 (NaN if λ1 λ2 ≤ 0)."""
    roots = [complex(r["real_per_s"], r["imag_radps"]) for r in records if r.get("family") == family]
    if len(roots) != 2:
        return np.nan, np.nan
    prod, total = (roots[0] * roots[1]).real, (roots[0] + roots[1]).real
    if not prod > 0:
        return np.nan, np.nan
    wn = float(np.sqrt(prod))
    return wn, float(-total / (2.0 * wn))


def _nan_records(n: int = 4) -> list[dict[str, Any]]:
    return [{"mode": None, "family": None} | {k: np.nan for k in EIGEN_COLUMNS[2:]} for _ in range(n)]


ID_COLUMNS = (
    "source",
    "maneuver",
    "s",
    "alpha_deg",
    "flaperon_deg",
    "incidence_deg",
    "boom_deg",
    "tail_incidence_deg",
    "gamma_deg",
    "elevator_deg",
    "V_mps",
    "thrust_N",
    "x_cg_m",
    "status",
    "in_database",
)


def analyse(
    model: AircraftModel,
    trim: pd.DataFrame,
    *,
    step_deg: float = DEFAULT_STEP_DEG,
    speed_step: float = DEFAULT_SPEED_STEP,
    check_eom: bool = True,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(plants, eigenvalues) for every row of ``trim`` (columns of the trim artifacts plus
    ``source``, ``maneuver``, ``s``); rows not trimmed get NaN entries and keep their status.

    With ``check_eom`` each plant is compared with :func:`eom_jacobian` (columns
    ``eom_entry_error`` and ``eom_eigenvalue_error``, see :func:`plant_check`)."""
    g = model.aircraft.gravity_mps2
    plant_rows, eig_rows = [], []
    for point, row in enumerate(trim.to_dict("records")):
        ident = {"point": point} | {k: row.get(k) for k in ID_COLUMNS}
        ident["Iy_kgm2"] = float(model.mass(np.radians(float(row["boom_deg"]))).Iy_kgm2)
        ok = row["status"] == TRIMMED and np.isfinite(row["V_mps"])
        if ok:
            d = stability_derivatives(model, row, step_deg=step_deg, speed_step=speed_step)
            D = dimensional_derivatives(model, row, d)
            A, B = plant_from_dimensional(D, float(row["V_mps"]), _gamma(row), g)
            recs = modes(A, V=float(row["V_mps"]))
            check = plant_check(A, eom_jacobian(model, row)) if check_eom else (np.nan, np.nan)
        else:
            d = dict.fromkeys((*DERIVATIVES, "CD_q", "CD_alphadot", *DATCOM), np.nan)
            D = dict.fromkeys(DIMENSIONAL, np.nan)
            A, B = np.full((4, 4), np.nan), np.full(4, np.nan)
            recs = _nan_records()
            check = (np.nan, np.nan)
        entries = {"eom_entry_error": check[0], "eom_eigenvalue_error": check[1]}
        entries |= {f"a{i + 1}{j + 1}": float(A[i, j]) for i in range(4) for j in range(4)}
        entries |= {f"b{i + 1}": float(B[i]) for i in range(4)}
        for family, tag in (("short_period", "sp"), ("phugoid", "ph")):
            wn, zeta = equivalent_second_order(recs, family)
            entries |= {f"{tag}_wn_radps": wn, f"{tag}_zeta": zeta}
        plant_rows.append(ident | entries | d | D)
        eig_rows.extend(ident | r for r in recs)
    plants = pd.DataFrame(plant_rows)
    eig = pd.DataFrame(eig_rows)
    return plants, eig


def trim_frame(sweep: pd.DataFrame, maneuvers: pd.DataFrame) -> pd.DataFrame:
    """Both trim artifacts as one frame with ``source`` (sweep/maneuver), ``maneuver`` and ``s``."""
    sw = sweep.copy()
    sw.insert(0, "source", "sweep")
    sw.insert(1, "maneuver", None)
    sw.insert(2, "s", np.nan)
    mv = maneuvers.copy()
    mv.insert(0, "source", "maneuver")
    return pd.concat([sw, mv], ignore_index=True)


def summary(eig: pd.DataFrame) -> dict[str, Any]:
    """Mode counts and the short-period / phugoid ranges, for the artifact's metadata and the log."""
    ok = eig.dropna(subset=["mode"])
    out: dict[str, Any] = {
        "modes": {
            str(k): int(v)
            for k, v in ok.groupby("point")["mode"].agg(lambda m: "+".join(sorted(set(m)))).value_counts().items()
        }
    }
    for mode in ("short_period", "phugoid"):
        sub = ok[(ok["mode"] == mode) & (ok["imag_radps"] > 0)]
        if len(sub):
            out[mode] = {
                "wn_radps": [float(sub.wn_radps.min()), float(sub.wn_radps.max())],
                "zeta": [float(sub.zeta.min()), float(sub.zeta.max())],
            }
    out["unstable_points"] = int(ok[ok["real_per_s"] > 0]["point"].nunique())
    return out


def check_summary(plants: pd.DataFrame) -> dict[str, float]:
    """Largest plant-vs-EOM-Jacobian differences over the trimmed points."""
    ok = plants.dropna(subset=["eom_eigenvalue_error"])
    if ok.empty:
        return {}
    return {
        "max_entry_error": float(ok["eom_entry_error"].max()),
        "max_eigenvalue_error": float(ok["eom_eigenvalue_error"].max()),
        "points_eigenvalue_error_over_2pct": int((ok["eom_eigenvalue_error"] > 0.02).sum()),
    }
