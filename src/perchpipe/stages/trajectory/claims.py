"""The dissertation's qualitative results (orderings of the undershoot) checked on a study summary."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd


def _usable(frame: pd.DataFrame) -> pd.DataFrame:
    return frame[frame["success"].astype(bool) & frame["undershoot"].notna()]


def _sequence(rows: pd.DataFrame, key: str) -> tuple[list[float], list[float]]:
    rows = rows.sort_values(key)
    return rows[key].astype(float).tolist(), rows["undershoot"].astype(float).tolist()


def _fmt(values: list[float]) -> str:
    return ", ".join(f"{v:.4g}" for v in values)


def orderings(frame: pd.DataFrame, baseline: Mapping[str, float], *, tolerance: float = 1e-3) -> pd.DataFrame:
    """The qualitative results of the dissertation (Figs 3.8–3.23) checked on a study
    summary (:func:`~perchpipe.stages.trajectory.summary.summary`'s frame): one row per claim with
    ``holds`` True/False, or None when a case it needs is absent or failed, and the numbers behind
    it (``evidence``).

    "Falls with" means non-increasing within ``tolerance`` (l). For T/W and α_max the
    feasible sets are nested, so the *global* optimum cannot rise: a rise shows a local optimum.
    """
    ok = _usable(frame)
    T0, a0, v0 = (float(baseline[k]) for k in ("thrust_to_weight", "alpha_max_deg", "final_speed"))
    at = lambda df, **kw: df[np.logical_and.reduce([np.isclose(df[k].astype(float), v) for k, v in kw.items()])]  # noqa: E731
    pm = ok[ok["kind"] == "point_mass"]
    rows: list[dict[str, Any]] = []

    def claim(name: str, text: str, holds: bool | None, evidence: str) -> None:
        rows.append({"claim": name, "statement": text, "holds": holds, "evidence": evidence})

    def falling(name: str, text: str, df: pd.DataFrame, key: str, label: str) -> None:
        x, J = _sequence(df, key)
        holds = bool(np.all(np.diff(J) <= tolerance)) if len(J) >= 2 else None
        claim(name, text, holds, f"{label} {_fmt(x)}: undershoot {_fmt(J)} l")

    falling(
        "point_mass_thrust",
        "point mass: undershoot falls with T/W",
        at(pm, alpha_max_deg=a0, final_speed=v0),
        "thrust_to_weight",
        "T/W",
    )
    falling(
        "point_mass_alpha_max",
        "point mass: undershoot falls with alpha_max",
        at(pm, thrust_to_weight=T0, final_speed=v0),
        "alpha_max_deg",
        "alpha_max",
    )
    falling(
        "point_mass_final_speed",
        "point mass: a larger allowed final speed gives less undershoot",
        at(pm, thrust_to_weight=T0, alpha_max_deg=a0),
        "final_speed",
        "V_f",
    )
    for kind in ("conventional", "morphing"):
        ac = at(ok[(ok["kind"] == kind) & (ok["cg"] == "neutral")], alpha_max_deg=a0, final_speed=v0)
        falling(f"{kind}_thrust", f"{kind}: undershoot falls with T/W (neutral c.g.)", ac, "thrust_to_weight", "T/W")
    # point mass <= morphing <= conventional at equal T/W (neutral c.g.)
    base = at(ok, alpha_max_deg=a0, final_speed=v0)
    held, parts = [], []
    order = ("point_mass", "morphing", "conventional")
    for T in sorted(set(base["thrust_to_weight"].astype(float))):
        J = {
            k: at(
                base[(base["kind"] == k) & ((base["kind"] == "point_mass") | (base["cg"] == "neutral"))],
                thrust_to_weight=T,
            )["undershoot"]
            for k in order
        }
        if all(len(v) for v in J.values()):
            j = [float(J[k].iloc[0]) for k in order]
            held.append(j[0] <= j[1] + tolerance and j[1] <= j[2] + tolerance)
            parts.append(f"T/W {T:g}: {_fmt(j)} l")
    claim(
        "point_mass_morphing_conventional",
        "point mass <= morphing <= conventional at equal T/W",
        bool(all(held)) if held else None,
        "; ".join(parts) or "no T/W with all three kinds",
    )
    cg = {}
    for kind in ("conventional", "morphing"):
        d = at(ok[ok["kind"] == kind], thrust_to_weight=T0, alpha_max_deg=a0, final_speed=v0)
        cg[kind] = {str(r.cg): float(r.undershoot) for r in d.itertuples()}
    c = cg["conventional"]
    have = {"stable", "neutral", "unstable"} <= set(c)
    claim(
        "conventional_cg_order",
        "conventional: unstable < neutral < stable c.g.",
        (c["unstable"] < c["neutral"] < c["stable"]) if have else None,
        ", ".join(f"{k} {v:.4g}" for k, v in sorted(c.items())) + " l",
    )
    claim(
        "conventional_unstable_below_stable",
        "conventional: an unstable c.g. gives less undershoot than a stable one",
        (c["unstable"] < c["stable"]) if {"stable", "unstable"} <= set(c) else None,
        ", ".join(f"{k} {v:.4g}" for k, v in sorted(c.items())) + " l",
    )
    spread = {k: (max(v.values()) - min(v.values())) if len(v) >= 2 else None for k, v in cg.items()}
    claim(
        "morphing_cg_insensitive",
        "morphing: the undershoot is less sensitive to the c.g. than the conventional's",
        (spread["morphing"] < spread["conventional"]) if None not in spread.values() else None,
        "spread over c.g.: " + ", ".join(f"{k} {'n/a' if v is None else f'{v:.4g}'}" for k, v in spread.items()) + " l",
    )
    dives = ok[(ok["thrust_to_weight"].astype(float) >= 0.25 - 1e-9) & ok["dive_success"].astype(bool)]
    claim(
        "no_dive_at_high_thrust",
        "T/W >= 0.25: the dive needs no altitude (< 0.05 l)",
        bool((dives["dive_altitude"].astype(float) < 0.05).all()) if len(dives) else None,
        ", ".join(f"{r.name} {float(r.dive_altitude):.3g}" for r in dives.itertuples())
        or "no solved dive at T/W >= 0.25",
    )
    if "authority_both_fraction" in ok:
        a = {
            k: at(
                ok[(ok["kind"] == k) & (ok["cg"] == "neutral")], thrust_to_weight=T0, alpha_max_deg=a0, final_speed=v0
            )["authority_both_fraction"].dropna()
            for k in ("conventional", "morphing")
        }
        have = all(len(v) for v in a.values())
        claim(
            "morphing_keeps_authority",
            "morphing keeps elevator authority both ways over more of the manoeuvre",
            bool(a["morphing"].iloc[0] > a["conventional"].iloc[0]) if have else None,
            (
                f"fraction of the manoeuvre with both: conventional {a['conventional'].iloc[0]:.3f}, "
                f"morphing {a['morphing'].iloc[0]:.3f}"
            )
            if have
            else "cases missing",
        )
    return pd.DataFrame(rows, columns=["claim", "statement", "holds", "evidence"])
