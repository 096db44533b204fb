"""The trajectory study's cases: which optimisations exist, from the ``trajectories`` config section.

Standard library only: Snakemake imports this module when it parses the workflow.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

KINDS = ("point_mass", "conventional", "morphing")


@dataclass(frozen=True)
class Case:
    """One trajectory optimisation (angles in degrees, speeds in √(g l))."""

    name: str
    kind: str
    thrust_to_weight: float
    alpha_max_deg: float
    final_speed: float
    cg: str = "neutral"
    group: str = ""  # the sweep the case belongs to (a figure's legend)


def _num(x: float) -> str:
    return f"{x:g}".replace(".", "p").replace("-", "m")


def cases(cfg: Mapping[str, Any]) -> dict[str, Case]:
    """All cases of the study, by name (deterministic order); raises ValueError naming a bad case."""
    base = cfg["baseline"]
    out: dict[str, Case] = {}

    def add(kind, group, T, amax, vf, cg="neutral"):
        name = f"{kind}_T{_num(T)}_a{_num(amax)}_vf{_num(vf)}" + ("" if kind == "point_mass" else f"_{cg}")
        c = out.get(name) or Case(name, kind, float(T), float(amax), float(vf), cg, group)
        out[name] = c if c.group else replace(c, group=group)

    pm = cfg["point_mass"]
    for amax in pm["alpha_max_deg"]:
        add("point_mass", "alpha_max", base["thrust_to_weight"], amax, base["final_speed"])
    for T in pm["thrust_to_weight"]:
        add("point_mass", "thrust", T, base["alpha_max_deg"], base["final_speed"])
    for vf in pm["final_speed"]:
        add("point_mass", "final_speed", base["thrust_to_weight"], base["alpha_max_deg"], vf)
    for kind in cfg["aircraft"]["configurations"]:
        for cg in cfg["aircraft"]["cg"]:
            add(kind, "cg", base["thrust_to_weight"], base["alpha_max_deg"], base["final_speed"], cg)
        for T in cfg["aircraft"]["thrust_to_weight"]:
            add(kind, "thrust", T, base["alpha_max_deg"], base["final_speed"])
    for kind in cfg["aircraft"].get("alpha_max_configurations", []):
        for amax in cfg["aircraft"].get("alpha_max_deg", []):
            add(kind, "alpha_max", base["thrust_to_weight"], amax, base["final_speed"])
    for c in out.values():
        validate_case(c, cfg)
    return out


#: the keys of ``trajectories`` that list the sweeps (which cases exist), not how one is solved
SWEEP_KEYS = {
    "point_mass": ("alpha_max_deg", "thrust_to_weight", "final_speed"),
    "aircraft": ("configurations", "cg", "thrust_to_weight", "alpha_max_deg", "alpha_max_configurations"),
}


def case_settings(cfg: Mapping[str, Any], c: Case) -> dict[str, Any]:
    """The slice of ``trajectories`` that one case's solve depends on (rule ``trajectory``'s
    params): the solver settings, without the sweep lists, the baseline and the other kind's
    section (and the cross-check's settings), and only this case's c.g. margin. Adding a case to a
    sweep then runs that case alone, not the whole study."""
    out = {k: v for k, v in cfg.items() if k not in ("baseline", "point_mass", "aircraft", "crosscheck")}
    section = "point_mass" if c.kind == "point_mass" else "aircraft"
    if "search" in cfg:  # only this class's search budget
        out["search"] = {k: v for k, v in cfg["search"].items() if k not in ("point_mass", "aircraft") or k == section}
    out[section] = {k: v for k, v in cfg[section].items() if k not in SWEEP_KEYS[section]}
    if c.kind != "point_mass":
        margins = cfg["aircraft"]["cg_static_margin"]
        out["aircraft"]["cg_static_margin"] = {c.cg: margins[c.cg]} if c.cg in margins else {}
    return out


def validate_case(c: Case, cfg: Mapping[str, Any]) -> None:
    """Contradictory or impossible bounds fail here, naming the case, before any solve."""
    lo, hi = cfg["V0_bounds"]
    problems = []
    if c.kind not in KINDS:
        problems.append(f"kind {c.kind!r} is not one of {KINDS}")
    if not 0 < c.alpha_max_deg <= 90:
        problems.append(f"alpha_max_deg {c.alpha_max_deg} must be in (0, 90]")
    if c.thrust_to_weight < 0:
        problems.append(f"thrust_to_weight {c.thrust_to_weight} must be >= 0")
    if not 0 <= c.final_speed < hi:
        problems.append(f"final_speed {c.final_speed} must be >= 0 and below the largest start speed {hi} (V0_bounds)")
    if not 0 < lo <= hi:
        problems.append(f"V0_bounds {cfg['V0_bounds']} must satisfy 0 < lower <= upper")
    if c.kind != "point_mass" and c.cg not in cfg["aircraft"]["cg_static_margin"]:
        problems.append(f"cg {c.cg!r} has no entry in aircraft.cg_static_margin")
    if problems:
        raise ValueError(f"trajectory case {c.name}: " + "; ".join(problems))
