"""Chapter 1 gull-wing study (Ch. 1, (1.40)–(1.41)): Table 1.1, spanwise distributions, c.p. shift.

Products, each a frame computed from a :class:`WingStudySettings` (the ``wing_study`` stage,
:mod:`perchpipe.stages.wing_study`, builds it from the config and writes the artifacts):

* ``table_1_1``: L, D, L/D for both gull families at the configured curvatures,
  with the dissertation's published values beside ours;
* ``sweep``: the same quantities over a fine sweep of the curvature ``a``;
* ``distributions``: spanwise Γ, downwash, lift and drag per length (Figs 1.4–1.7);
* ``planforms``: leading/trailing-edge outlines for the planform pictures (Figs 1.3, 1.8);
* ``cp_shift``: c.p. of untwisted and twisted constant-span wings and the c.g. (Fig. 1.9).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd

from perchpipe.aero import geometry, liftingline

FAMILIES = ("constant_span", "constant_arc_length")

#: Table 1.1 of the dissertation: a -> family -> (L N, D N, L/D).
PUBLISHED_TABLE_1_1: dict[float, dict[str, tuple[float, float, float]]] = {
    0.0: {"constant_span": (0.0645, 5.436e-4, 118.6), "constant_arc_length": (0.0645, 5.436e-4, 118.6)},
    0.1: {"constant_span": (0.0695, 6.296e-4, 110.3), "constant_arc_length": (0.063, 7.287e-4, 86.45)},
    0.2: {"constant_span": (0.0688, 6.248e-4, 110.0), "constant_arc_length": (0.0417, 8.999e-4, 46.31)},
}

#: Tolerances for calling a published row reproduced (the issue's a = 0 targets).
REPRODUCED_REL_TOL = {"lift_N": 0.01, "drag_N": 0.01, "lift_to_drag": 0.005}

#: The text's claim for Fig. 1.9: a twist of 5° shifts the c.p. forward by 18 % of c0.
PUBLISHED_CP_SHIFT_ROOT_CHORD = 0.18

DIFFERS_NOTE = (
    "differs: not reproducible with the validated kernel. The published a > 0 rows have drag rising "
    "with curvature in both families; the lifting line, checked against a vortex lattice on the same "
    "curved wing, gives it falling (docs/methods/ch1-lifting-line.md, Table 1.1)"
)


@dataclasses.dataclass(frozen=True)
class WingStudySettings:
    """The study's wing, flow and curvature values (``config["wing_study"]``); angles in degrees.

    Each product's job is given only the keys it uses (``workflow/rules/wing_study.smk``), so a
    value a product does not use may be None.
    """

    span_m: float | None = None
    aspect_ratio: float | None = None
    alpha_deg: float | None = None
    rho_kgpm3: float | None = None
    speed_mps: float | None = None
    m: int | None = None
    M: int | None = None
    table_a: tuple[float, ...] | None = None
    sweep_a: tuple[float, float, int] | None = None  # numpy.linspace(start, stop, num)
    distribution_a: tuple[float, ...] | None = None
    twist_max_deg: float | None = None

    def sweep_values(self) -> np.ndarray:
        """The curvatures a of the sweep."""
        start, stop, num = self.sweep_a
        return np.linspace(start, stop, num)


def _wing(cfg: WingStudySettings, a: float, family: str, twist_max_deg: float = 0.0) -> geometry.Planform:
    return geometry.gull(
        float(a),
        family,
        span=cfg.span_m,
        aspect_ratio=cfg.aspect_ratio,
        twist_max_deg=twist_max_deg,
    )


def _solve(cfg: WingStudySettings, wing: geometry.Planform) -> liftingline.LiftingLineResult:
    return liftingline.solve(
        wing,
        np.radians(cfg.alpha_deg),
        m=cfg.m,
        M=cfg.M,
        rho_kgpm3=cfg.rho_kgpm3,
        speed_mps=cfg.speed_mps,
    )


def wing_summary(cfg: WingStudySettings, a_values: np.ndarray) -> pd.DataFrame:
    """One row per (family, a): integrated loads of the untwisted gull wing."""
    rows = []
    for family in FAMILIES:
        for a in a_values:
            wing = _wing(cfg, a, family)
            res = _solve(cfg, wing)
            rows.append(
                {
                    "family": family,
                    "a": float(a),
                    "span_m": wing.span,
                    "area_m2": res.S,
                    "aspect_ratio": res.aspect_ratio,
                    "mac_m": res.mac,
                    "lift_N": res.lift_N,
                    "drag_N": res.drag_N,
                    "lift_to_drag": res.lift_N / res.drag_N,
                    "CL": res.CL,
                    "CDi": res.CDi,
                    "e": res.e,
                    "x_cp_m": res.x_cp,
                    "x_cg_m": res.x_cg,
                }
            )
    return pd.DataFrame(rows)


def table_1_1(cfg: WingStudySettings) -> pd.DataFrame:
    """Table 1.1 with published values, relative differences and a verdict per row."""
    df = wing_summary(cfg, np.asarray(cfg.table_a, dtype=float))
    published = [
        PUBLISHED_TABLE_1_1.get(round(a, 10), {}).get(fam, (np.nan,) * 3) for fam, a in zip(df["family"], df["a"])
    ]
    pub = np.array(published, dtype=float)
    same_conditions = bool(
        np.isclose(cfg.span_m, 2.0)
        and np.isclose(cfg.aspect_ratio, 10.0)
        and np.isclose(cfg.alpha_deg, 3.0)
        and np.isclose(cfg.rho_kgpm3, 1.225)
        and np.isclose(cfg.speed_mps, 1.0)
    )
    verdicts = np.full(len(df), "no published value", dtype=object)
    for i, key in enumerate(("lift_N", "drag_N", "lift_to_drag")):
        df[f"published_{key}"] = pub[:, i]
        df[f"rel_diff_{key}"] = df[key] / pub[:, i] - 1.0
    has_pub = np.isfinite(pub[:, 0])
    within = np.all([np.abs(df[f"rel_diff_{k}"]) <= tol for k, tol in REPRODUCED_REL_TOL.items()], axis=0)
    if not same_conditions:
        verdicts[has_pub] = "published value at other flow conditions (span 2 m, AR 10, 3°, 1.225 kg/m³, 1 m/s)"
    else:
        verdicts[has_pub & within] = "reproduced"
        verdicts[has_pub & ~within] = DIFFERS_NOTE
    df["verdict"] = verdicts
    return df


def distributions(cfg: WingStudySettings) -> pd.DataFrame:
    """Spanwise loads at the Multhopp stations for each (family, a) in ``distribution_a``."""
    frames = []
    speed = cfg.speed_mps
    for family in FAMILIES:
        for a in np.asarray(cfg.distribution_a, dtype=float):
            res = _solve(cfg, _wing(cfg, a, family))
            frames.append(
                pd.DataFrame(
                    {
                        "family": family,
                        "a": float(a),
                        "y_m": res.y,
                        "x_qc_m": res.x_qc_m,
                        "chord_m": res.chord_m,
                        "circulation_m2ps": res.gamma * speed,
                        "downwash_deg": np.degrees(res.downwash_rad),
                        "alpha_eff_deg": np.degrees(res.alpha_eff_rad),
                        "cl": res.cl,
                        "cd": res.cd,
                        "lift_per_span_Npm": res.lift_per_span_Npm,
                        "drag_per_span_Npm": res.drag_per_span_Npm,
                    }
                )
            )
    return pd.concat(frames, ignore_index=True)


def planforms(cfg: WingStudySettings, n: int = 201) -> pd.DataFrame:
    """Leading- and trailing-edge outlines (tip to tip, tips included) for Figs 1.3 and 1.8."""
    frames = []
    phi = np.linspace(0.0, np.pi, n)
    for family in FAMILIES:
        for a in np.asarray(cfg.distribution_a, dtype=float):
            wing = _wing(cfg, a, family)
            y = wing.semispan * np.cos(phi)
            x, c = wing.x_qc(y), wing.c(y)
            frames.append(
                pd.DataFrame(
                    {
                        "family": family,
                        "a": float(a),
                        "y_m": y,
                        "x_qc_m": x,
                        "x_le_m": x - 0.25 * c,
                        "x_te_m": x + 0.75 * c,
                        "x_cg_m": wing.x_cg,
                    }
                )
            )
    return pd.concat(frames, ignore_index=True)


def cp_shift(cfg: WingStudySettings) -> pd.DataFrame:
    """c.p. of untwisted and twisted constant-span gull wings and the c.g. over the a sweep (Fig 1.9)."""
    twist = cfg.twist_max_deg
    rows = []
    for a in cfg.sweep_values():
        plain = _solve(cfg, _wing(cfg, a, "constant_span"))
        twisted = _solve(cfg, _wing(cfg, a, "constant_span", twist))
        rows.append(
            {
                "a": float(a),
                "x_cp_untwisted_m": plain.x_cp,
                "x_cp_twisted_m": twisted.x_cp,
                "x_cg_m": plain.x_cg,
                "x_cg_twisted_m": twisted.x_cg,
                "lift_untwisted_N": plain.lift_N,
                "lift_twisted_N": twisted.lift_N,
            }
        )
    df = pd.DataFrame(rows)
    root_chord = 8.0 * 0.5 * cfg.span_m / (np.pi * cfg.aspect_ratio)
    straight = df["x_cp_untwisted_m"].iloc[int(np.argmin(np.abs(df["a"])))]
    df["cp_shift_twisted_root_chords"] = (straight - df["x_cp_twisted_m"]) / root_chord
    df["cp_shift_by_twist_root_chords"] = (df["x_cp_untwisted_m"] - df["x_cp_twisted_m"]) / root_chord
    return df


def sweep(cfg: WingStudySettings) -> pd.DataFrame:
    """Integrated loads of both families over the sweep of a."""
    return wing_summary(cfg, cfg.sweep_values())


#: The study's products by name: product -> function of the settings.
PRODUCTS = {
    "table_1_1": table_1_1,
    "sweep": sweep,
    "distributions": distributions,
    "planforms": planforms,
    "cp_shift": cp_shift,
}
