"""``perchpipe wing``: one extended lifting-line analysis of a planform (Ch. 1), loads per angle of attack.

Options come from the command line or a ``--yaml`` file (the long option names, ``_`` for ``-``);
the planform is built with :mod:`perchpipe.aero.geometry` and solved with
:mod:`perchpipe.aero.liftingline`, with thin-airfoil sections or, with ``--polar``, a section polar
on every station; the spanwise distributions can be written to a Parquet or CSV file.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import warnings
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from perchpipe.tools.cli.common import (
    PROG,
    CommandFailed,
    UsageError,
    _argtype,
    _float,
    _one_line,
    _positive_float,
    _read_polar,
    _stations,
)

if TYPE_CHECKING:  # heavy imports stay lazy at run time (fast -h)
    import pandas as pd

    from perchpipe.aero.geometry import Planform
    from perchpipe.aero.liftingline import LiftingLineResult, LiftingLineSystem, SectionTables
    from perchpipe.aero.polars import PolarTable

#: Ranges of ``perchpipe wing``'s numbers: angles where the linear lifting line means something
#: (those of the config's wing_study keys), gull shapes of the study's kind (|a| up to the
#: config's 0.5), and station counts whose m x M influence matrices stay below 1 GiB of memory
#: (measured: docs/decisions.md).
WING_RANGES: dict[str, tuple[float, float]] = {
    "alpha_deg": (-20.0, 20.0),
    "twist_deg": (-20.0, 20.0),
    "gull_a": (-0.5, 0.5),
    "sweep_deg": (-60.0, 60.0),
    "m": (3, 2001),
    "M": (3, 4001),
}


def _ranged(parse: Callable[[Any], Any], key: str) -> Callable[[Any], Any]:
    """``parse``, then a check that the number lies in ``WING_RANGES[key]`` (inclusive)."""
    lo, hi = WING_RANGES[key]

    def check(value: Any) -> Any:
        number = parse(value)
        if not lo <= number <= hi:
            raise ValueError(f"expected a value from {lo:g} to {hi:g}, got {value!r}")
        return number

    return check


def _alpha_list(value: Any) -> list[float]:
    """One angle or a list of angles, in degrees (each within ``WING_RANGES["alpha_deg"]``)."""
    values = value if isinstance(value, (list, tuple)) else [value]
    if not values:
        raise ValueError("expected at least one angle")
    return [_angle(v) for v in values]


_angle = _ranged(_float, "alpha_deg")


PLANFORMS = ("elliptic", "rectangular", "trapezoidal", "gull")
GULL_FAMILIES = ("constant_span", "constant_arc_length")

#: Geometry keys each planform takes (besides the solver keys, which all take).
PLANFORM_KEYS: dict[str, tuple[str, ...]] = {
    "elliptic": ("span_m", "aspect_ratio"),
    "rectangular": ("span_m", "aspect_ratio", "sweep_deg"),
    "trapezoidal": ("span_m", "aspect_ratio", "root_chord_m", "taper", "sweep_deg"),
    "gull": ("span_m", "aspect_ratio", "gull_a", "family", "twist_deg"),
}


def _family(value: Any) -> str:
    if value not in GULL_FAMILIES:
        raise ValueError(f"expected one of {', '.join(GULL_FAMILIES)}, got {value!r}")
    return str(value)


def _planform_name(value: Any) -> str:
    if value not in PLANFORMS:
        raise ValueError(f"expected one of {', '.join(PLANFORMS)}, got {value!r}")
    return str(value)


def _path_text(value: Any) -> str:
    if not isinstance(value, str) or not value:
        raise ValueError(f"expected a file path, got {value!r}")
    return value


#: Every key of ``perchpipe wing`` (= the --yaml keys = the argparse dests): parser and default.
#: A default of None means "not set" (M defaults to m, root_chord_m to the aspect ratio's).
WING_KEYS: dict[str, tuple[Callable[[Any], Any], Any]] = {
    "planform": (_planform_name, None),
    "span_m": (_positive_float, 2.0),
    "aspect_ratio": (_positive_float, 10.0),
    "root_chord_m": (_positive_float, None),
    "taper": (_positive_float, 1.0),
    "sweep_deg": (_ranged(_float, "sweep_deg"), 0.0),
    "gull_a": (_ranged(_float, "gull_a"), 0.0),
    "family": (_family, "constant_span"),
    "twist_deg": (_ranged(_float, "twist_deg"), 0.0),
    "alpha_deg": (_alpha_list, [3.0]),
    "m": (_ranged(_stations, "m"), 101),
    "M": (_ranged(_stations, "M"), None),
    "rho_kgpm3": (_positive_float, 1.225),
    "speed_mps": (_positive_float, 1.0),
    "polar": (_path_text, None),
    "flap_deg": (_float, 0.0),
    "viscosity_pas": (_positive_float, 1.81e-5),
}

#: Keys that need --polar.
_POLAR_KEYS = ("flap_deg", "viscosity_pas")

#: Option spelling of each key, for messages.
_OPTION = {key: "--" + key.replace("_", "-") for key in WING_KEYS}
_OPTION.update(m="-m/--stations", M="-M/--trapezoid-points", gull_a="--gull-a")


def _read_yaml(path_text: str) -> dict[str, Any]:
    """The mapping of a ``--yaml`` file, read strictly (a duplicate key is an error), its keys
    checked and values parsed."""
    from perchpipe.tools.strict_yaml import YAMLFileError, loads_yaml

    path = Path(path_text)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise UsageError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise UsageError(f"{path}: cannot read: {exc}") from None
    if not text.strip():
        return {}
    try:
        data = loads_yaml(text, str(path))
    except YAMLFileError as exc:
        raise UsageError(str(exc)) from None
    out: dict[str, Any] = {}
    for key, value in data.items():
        if key not in WING_KEYS:
            raise UsageError(f"{path}: unknown key {key!r}; known keys: {', '.join(WING_KEYS)}")
        try:
            out[key] = WING_KEYS[key][0](value)
        except ValueError as exc:
            raise UsageError(f"{path}: key {key!r}: {exc}") from None
    return out


def _wing_settings(args: argparse.Namespace) -> dict[str, Any]:
    """Merge defaults < --yaml file < command-line flags; check the given keys against the planform."""
    given = _read_yaml(args.yaml) if args.yaml else {}
    for key in WING_KEYS:
        value = getattr(args, key)
        if value is not None:
            given[key] = value
    planform = given.get("planform")
    if planform is None:
        raise UsageError(
            "no planform given: use --planform {" + ",".join(PLANFORMS) + "} or a 'planform' key in --yaml"
        )
    accepted = set(PLANFORM_KEYS[planform]) | {"planform", "alpha_deg", "m", "M", "rho_kgpm3", "speed_mps", "polar"}
    if given.get("polar") is not None:
        accepted |= set(_POLAR_KEYS)
    for key in given:
        if key not in accepted:
            if key in _POLAR_KEYS:
                raise UsageError(f"{_OPTION[key]} needs --polar (it sets the tabulated sections)")
            raise UsageError(
                f"{_OPTION[key]} does not apply to the {planform} planform (it takes "
                f"{', '.join(_OPTION[k] for k in PLANFORM_KEYS[planform])})"
            )
    if planform == "trapezoidal" and "root_chord_m" in given and "aspect_ratio" in given:
        raise UsageError("give the trapezoidal planform either --aspect-ratio or --root-chord-m, not both")
    # Only the keys this planform and section model use (they become the output's config slice).
    settings = {key: default for key, (_, default) in WING_KEYS.items() if key in accepted}
    settings.update(given)
    if planform == "trapezoidal":
        settings.pop("aspect_ratio" if "root_chord_m" in given else "root_chord_m")
    if settings["M"] is None:
        settings["M"] = settings["m"]
    return settings


def _planform(settings: Mapping[str, Any]) -> Planform:
    """Build the :class:`perchpipe.aero.geometry.Planform` the settings describe."""
    from perchpipe.aero import geometry

    kind = settings["planform"]
    span, aspect_ratio = settings["span_m"], settings.get("aspect_ratio")
    if kind == "elliptic":
        return geometry.elliptic(span, aspect_ratio)
    if kind == "rectangular":
        return geometry.rectangular(span, aspect_ratio, settings["sweep_deg"])
    if kind == "trapezoidal":
        taper = settings["taper"]
        root_chord = settings.get("root_chord_m")
        if root_chord is None:  # S = b c_r (1 + λ)/2 and AR = b²/S
            root_chord = 2.0 * span / (aspect_ratio * (1.0 + taper))
        return geometry.trapezoidal(span, root_chord, taper, settings["sweep_deg"])
    return geometry.gull(
        settings["gull_a"],
        settings["family"],
        span=span,
        aspect_ratio=aspect_ratio,
        twist_max_deg=settings["twist_deg"],
    )


def _section_tables(
    system: LiftingLineSystem, table: PolarTable, settings: Mapping[str, Any]
) -> tuple[SectionTables, str]:
    """Section tables of ``table`` at every station of ``system`` (via perchpipe.aero.tables), and a description."""
    import numpy as np

    from perchpipe.aero import tables as aero_tables

    lo, hi, step = float(table.alpha_deg[0]), float(table.alpha_deg[-1]), 0.25
    n = int(math.floor((hi - lo) / step + 1e-9))
    cfg = {
        "section_alpha_deg": {"start": lo, "stop": lo + n * step, "step": step},
        "rho_kgpm3": settings["rho_kgpm3"],
        "reference_speed_mps": settings["speed_mps"],
        "viscosity_pas": settings["viscosity_pas"],
    }
    flapped = np.full(system.m, settings["flap_deg"] != 0.0)
    tables = aero_tables.section_tables(system, {table.name: table}, [settings["flap_deg"]], flapped, cfg)
    reynolds = aero_tables.reynolds_numbers(system.chord_m, cfg)
    re_lo, re_hi = float(np.min(reynolds)), float(np.max(reynolds))
    described = f"polar {table.source} (flap {settings['flap_deg']:g} deg), section Re {re_lo:.3g}..{re_hi:.3g}"
    if table.reynolds.size > 1 and (re_lo < table.reynolds[0] or re_hi > table.reynolds[-1]):
        described += f" [polar covers Re {table.reynolds[0]:.3g}..{table.reynolds[-1]:.3g}; clamped outside]"
    return tables, described


def _distributions(
    result: LiftingLineResult, system: LiftingLineSystem, alpha_deg: Sequence[float], speed: float
) -> pd.DataFrame:
    """Spanwise distributions, one block of m rows per angle of attack (units in the names)."""
    import numpy as np
    import pandas as pd

    frames = []
    for i, alpha in enumerate(alpha_deg):
        frames.append(
            pd.DataFrame(
                {
                    "alpha_deg": float(alpha),
                    "y_m": result.y,
                    "chord_m": result.chord_m,
                    "x_qc_m": result.x_qc_m,
                    "twist_deg": np.degrees(system.twist_rad),
                    "cl": result.cl[i],
                    "cd": result.cd[i],
                    "cm": result.cm[i],
                    "circulation_m2ps": result.gamma[i] * speed,
                    "downwash_deg": np.degrees(result.downwash_rad[i]),
                    "alpha_eff_deg": np.degrees(result.alpha_eff_rad[i]),
                    "lift_per_span_Npm": result.lift_per_span_Npm[i],
                    "drag_per_span_Npm": result.drag_per_span_Npm[i],
                }
            )
        )
    return pd.concat(frames, ignore_index=True)


def cmd_wing(args: argparse.Namespace) -> int:
    """``perchpipe wing``: one lifting-line analysis; loads per angle of attack, optional spanwise file."""
    import numpy as np
    import pandas as pd

    from perchpipe.aero import geometry, liftingline
    from perchpipe.tools.io import atomic_path, write_parquet

    settings = _wing_settings(args)
    output = Path(args.output) if args.output else None
    if output is not None and output.suffix.lower() not in (".parquet", ".csv"):
        raise UsageError(f"--output {output}: the file name must end in .parquet or .csv")
    alpha_deg = settings["alpha_deg"]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        polar = None if settings["polar"] is None else _read_polar(settings["polar"])
        try:
            planform = _planform(settings)
            if polar is not None:  # every station takes the polar's airfoil
                planform = dataclasses.replace(planform, airfoil_stations=((0.0, polar.name),))
            system = liftingline.build(planform, m=settings["m"], M=settings["M"])
        except geometry.PlanformError as exc:
            raise UsageError(f"invalid planform: {exc}") from None
        if polar is None:
            sections = "thin-airfoil sections (lift slope 2*pi, zero-lift angle 0)"
            result = system.solve(
                np.radians(alpha_deg), rho_kgpm3=settings["rho_kgpm3"], speed_mps=settings["speed_mps"]
            )
        else:
            tables, sections = _section_tables(system, polar, settings)
            result = system.solve_sections(
                np.radians(alpha_deg),
                tables,
                max_iter=300,
                rho_kgpm3=settings["rho_kgpm3"],
                speed_mps=settings["speed_mps"],
            )
    for message in dict.fromkeys(_one_line(str(w.message)) for w in caught):
        print(f"{PROG}: warning: {message}", file=sys.stderr)

    loads = pd.DataFrame(
        {
            "alpha_deg": alpha_deg,
            "CL": result.CL,
            "CDi": result.CDi,
            "e": result.e,
            "CM": result.CM,
            "x_cp_m": result.x_cp,
            "lift_N": result.lift_N,
            "drag_N": result.drag_N,
        }
    )
    if settings["polar"] is not None:
        loads.insert(3, "CD", result.CD)
        loads["converged"] = result.converged
        loads["in_polar_range"] = result.in_polar_range
    print(
        f"{planform.name} wing: span {result.span:.6g} m, area {result.S:.6g} m2, aspect ratio "
        f"{result.aspect_ratio:.6g}, mac {result.mac:.6g} m, x_cg {result.x_cg:.6g} m; m = {system.m}, M = {system.M}"
    )
    print(
        f"{sections}; rho {settings['rho_kgpm3']:g} kg/m3, U {settings['speed_mps']:g} m/s; "
        "CM about x = 0, nose-up positive"
    )
    print(loads.to_string(index=False, float_format=lambda v: f"{v + 0.0:.6g}"))  # + 0.0: no "-0"
    if settings["polar"] is not None and not bool(np.all(result.converged)):
        print(
            f"{PROG}: warning: the section iteration did not converge at some angles (converged = False)",
            file=sys.stderr,
        )

    if output is not None:
        frame = _distributions(result, system, alpha_deg, settings["speed_mps"])
        try:
            if output.suffix.lower() == ".parquet":
                write_parquet(
                    frame,
                    output,
                    artifact="cli/wing_distributions",
                    config_slice=settings,
                    extra={
                        "sections": sections,
                        "loads": json.loads(loads.to_json(orient="records", double_precision=15)),
                        "units": "SI; angles in degrees where the column says _deg",
                    },
                )
            else:
                with atomic_path(output) as tmp:
                    frame.to_csv(tmp, index=False)
        except OSError as exc:
            raise CommandFailed(f"--output {output}: cannot write: {exc.strerror or exc}") from None
        print(f"wrote {output}: {len(frame)} rows ({len(alpha_deg)} angle(s) x {system.m} stations)")
    return 0


def add_parser(sub: Any) -> None:
    """Register ``wing`` on the subcommand parsers ``sub``."""
    wing = sub.add_parser(
        "wing",
        help="one lifting-line analysis of a planform (CL, CDi, e, CM per alpha)",
        description="Solve the extended (modified Weissinger) lifting line of Chapter 1 for one planform "
        "at one or several angles of attack and print the integrated loads. Without --polar the sections "
        "are thin-airfoil ones (lift slope 2*pi, zero-lift angle 0), as in the library. Every option can "
        "also be given as a key of a --yaml file: the long option name with '_' for '-' (span_m, "
        "aspect_ratio, alpha_deg: a number or a list, ...), and m, M for -m, -M; options on the "
        "command line override the file.",
        epilog="Planform keys: elliptic: --span-m --aspect-ratio; rectangular: + --sweep-deg; "
        "trapezoidal: --span-m, --aspect-ratio or --root-chord-m, --taper, --sweep-deg; "
        "gull: --span-m --aspect-ratio --gull-a --family --twist-deg. "
        "Example: perchpipe wing --planform gull --gull-a 0.1 --alpha-deg 3",
    )
    geo = wing.add_argument_group("planform")
    geo.add_argument(
        "--planform",
        type=_argtype(_planform_name, "planform"),
        metavar="{" + ",".join(PLANFORMS) + "}",
        help="planform family (required, here or in --yaml)",
    )
    geo.add_argument("--span-m", type=_argtype(_positive_float, "span"), help="projected span b, m (default 2)")
    geo.add_argument(
        "--aspect-ratio", type=_argtype(_positive_float, "aspect ratio"), help="aspect ratio b^2/S (default 10)"
    )
    geo.add_argument(
        "--root-chord-m",
        type=_argtype(_positive_float, "root chord"),
        help="trapezoidal only: root chord, m (instead of --aspect-ratio)",
    )
    geo.add_argument(
        "--taper",
        type=_argtype(_positive_float, "taper"),
        help="trapezoidal only: taper ratio c_tip/c_root (default 1)",
    )
    geo.add_argument(
        "--sweep-deg",
        type=_argtype(WING_KEYS["sweep_deg"][0], "sweep"),
        help="rectangular/trapezoidal: quarter-chord sweep, deg, aft positive, -60 to 60 (default 0)",
    )
    geo.add_argument(
        "--gull-a",
        type=_argtype(WING_KEYS["gull_a"][0], "gull a"),
        help="gull only: curvature parameter a, -0.5 to 0.5 (default 0: straight elliptic wing)",
    )
    geo.add_argument(
        "--family",
        type=_argtype(_family, "family"),
        metavar="{" + ",".join(GULL_FAMILIES) + "}",
        help="gull only: keep the span or the arc length of the curve (default constant_span)",
    )
    geo.add_argument(
        "--twist-deg",
        type=_argtype(WING_KEYS["twist_deg"][0], "twist"),
        help="gull only: maximum twist theta_max, deg, -20 to 20 (default 0)",
    )
    flow = wing.add_argument_group("flow and solver")
    flow.add_argument(
        "--alpha-deg",
        type=_argtype(_angle, "angle"),
        nargs="+",
        metavar="ALPHA",
        help="angle(s) of attack, deg, -20 to 20 (default 3)",
    )
    flow.add_argument(
        "-m",
        "--stations",
        dest="m",
        metavar="N",
        type=_argtype(WING_KEYS["m"][0], "stations"),
        help="Multhopp stations m, 3 to 2001 (default 101)",
    )
    flow.add_argument(
        "-M",
        "--trapezoid-points",
        dest="M",
        metavar="N",
        type=_argtype(WING_KEYS["M"][0], "points"),
        help="trapezoid-rule points M, 3 to 4001 (default: m)",
    )
    flow.add_argument(
        "--rho-kgpm3", type=_argtype(_positive_float, "density"), help="air density, kg/m^3 (default 1.225)"
    )
    flow.add_argument(
        "--speed-mps",
        type=_argtype(_positive_float, "speed"),
        help="freestream speed, m/s (default 1; sets the forces and, with --polar, the Reynolds numbers)",
    )
    flow.add_argument(
        "--polar",
        metavar="POLAR.parquet",
        help="section polar artifact (results/polars/<airfoil>.parquet) for every station; "
        "solves the nonlinear section iteration",
    )
    flow.add_argument(
        "--flap-deg",
        type=_argtype(_float, "flap"),
        help="with --polar: flap deflection on every station, deg (default 0)",
    )
    flow.add_argument(
        "--viscosity-pas",
        type=_argtype(_positive_float, "viscosity"),
        help="with --polar: dynamic viscosity for the Reynolds numbers, Pa s (default 1.81e-5)",
    )
    io_group = wing.add_argument_group("input and output")
    io_group.add_argument("--yaml", metavar="FILE", help="YAML mapping with any of the keys above")
    io_group.add_argument(
        "--output",
        "-o",
        metavar="FILE.parquet|.csv",
        help="write the spanwise distributions (y_m, chord_m, cl, circulation_m2ps, downwash_deg, ...)",
    )
    wing.set_defaults(func=cmd_wing)
