# Helpers shared by every stage: config slices, code hashes, input functions. No rules here.
#
# How reruns are decided (see also profiles/default/config.yaml):
#   * every job gets, as `params.cfg`, exactly the config slice it uses, in canonical form
#     (perchpipe.tools.canonical: keys sorted, every number a float), so only a real change of a
#     value it uses changes the params Snakemake records, and reruns it;
#   * every job gets, as `params.code`, a content hash of its adapter script and of every perchpipe
#     module the script imports, transitively (perchpipe.tools.codehash, which parses the sources
#     and imports none), so a real code edit reruns the stage and a `touch` (or a git checkout that
#     leaves the bytes alone) reruns nothing.
#
# Only the standard library, pyyaml and jsonschema are imported here and by the stage files when
# the workflow is parsed (`snakemake --lint` runs where Snakemake alone is installed); the
# scientific stack is imported by the jobs.

from pathlib import Path

import perchpipe.tools.canonical
import perchpipe.tools.codehash

SCRIPTS = Path(workflow.basedir) / "workflow" / "scripts"

# The config each rule's jobs receive as params, declared per rule by the stage files; the params
# are built from it, and perchpipe.tools.configdoc documents from it which key reruns which rule.
# A rule's entry is a list of uses of one section each ("aircraft": the aircraft file's content):
#   {"section": name}                         the whole section
#   {"section": name, "keys": (...)}          only these keys of it
#   {"section": name, "jobs": {job: (...)}}   each job of the rule only its own keys
#   {"section": name, "per_entry": True}      one job per entry of the section, each its own entry
CONFIG_USES = {}


def config_slice(*keys, section=None):
    """Canonical sub-dict of the (validated) config holding only `keys`.

    With `section` ("wing_study", ...), the keys are looked up in config[section] and the result
    is flat: config_slice("span_m", "m", section="wing_study") == {"m": 101.0, "span_m": 2.0}.
    """
    source = config if section is None else config[section]
    missing = [key for key in keys if key not in source]
    if missing:
        where = "config" if section is None else f"config[{section!r}]"
        raise KeyError(f"{where} has no key(s) {', '.join(missing)}")
    return perchpipe.tools.canonical.canonical({key: source[key] for key in keys})


def rule_config(rule):
    """params.cfg of `rule`, when its CONFIG_USES name one section besides the aircraft file, as
    the whole section or only its declared keys (flat, as config_slice)."""
    (use,) = [u for u in CONFIG_USES[rule] if u["section"] != "aircraft"]
    if "keys" in use:
        return config_slice(*use["keys"], section=use["section"])
    return perchpipe.tools.canonical.canonical(config[use["section"]])


def code_hash(adapter):
    """Content hash of the adapter script `adapter` (workflow/scripts/) and of every perchpipe
    module it imports, transitively."""
    return perchpipe.tools.codehash.script_code_hash(SCRIPTS / adapter)


def check_config(cfg):
    """Cross-field checks the JSON schema cannot express; fail before any job runs."""
    sweep = cfg["wing_study"]["sweep_a"]
    if sweep["stop"] < sweep["start"]:
        raise ValueError(f"config wing_study.sweep_a: stop ({sweep['stop']}) is below start ({sweep['start']})")


# ---------------------------------------------------------------------------- wing study


def wing_study_cfg(wildcards):
    """Config slice of one wing-study product (see WING_STUDY_KEYS in wing_study.smk)."""
    return config_slice(*WING_STUDY_KEYS[wildcards.product], section="wing_study")


def wing_figure_inputs(wildcards):
    """Named Parquet inputs of one wing-study figure: {product: path}."""
    return {product: f"results/wing_study/{product}.parquet" for product in WING_FIGURES[wildcards.fig]}


# ---------------------------------------------------------------------------- airfoil polars


def check_polar_config(cfg):
    """Cross-field checks of airfoils/polar_grid (alpha grid, increasing lists, file paths)."""
    import perchpipe.aero.polar_names

    grid = cfg["polar_grid"]
    perchpipe.aero.polar_names.check_alpha_grid(grid["alpha_deg"])  # raises ValueError naming the key
    for key in ("flap_deg", "reynolds"):
        values = grid[key]
        if any(b <= a for a, b in zip(values, values[1:])):
            raise ValueError(f"config polar_grid.{key}: must be strictly increasing, got {values}")


def polar_cfg(wildcards):
    """Config slice of one airfoil's polar job: its own entry, plus polar_grid for NeuralFoil."""
    entry = config["airfoils"][wildcards.airfoil]
    if entry["source"] == "neuralfoil":
        cfg = {"airfoil": entry, "polar_grid": config["polar_grid"]}
    else:  # a file polar uses neither the grid nor the hinge line
        cfg = {"airfoil": {k: v for k, v in entry.items() if k != "hinge_x_over_c"}}
    return perchpipe.tools.canonical.canonical(cfg)


def polar_inputs(wildcards):
    """Files one airfoil's polar is read from (a polar file, a .dat coordinate file), if any."""
    entry = config["airfoils"][wildcards.airfoil]
    if entry["source"] == "file":
        return [entry["path"]]
    import perchpipe.aero.polar_names

    return [entry["name"]] if perchpipe.aero.polar_names.is_coordinate_path(entry["name"]) else []


def tool_versions(*dists):
    """Installed versions of the distributions `dists` ({name: version}), for params."""
    from importlib.metadata import PackageNotFoundError, version

    out = {}
    for dist in dists:
        try:
            out[dist] = version(dist)
        except PackageNotFoundError:
            out[dist] = "missing"
    return out


# ---------------------------------------------------------------------------- aero database

import perchpipe.aircraft.schema

# Read strictly (a duplicate key or a syntax error names the file and line) and validate the
# aircraft against its schema before any job runs (every problem at once, each naming the file
# and key); a mapping here, the jobs build the Aircraft object from it.
AIRCRAFT = perchpipe.aircraft.schema.read_aircraft_file(
    Path(workflow.basedir) / config["aircraft"], name=config["aircraft"]
)

# Airfoil keys each aero component lofts (the wing's stations; the tail's one airfoil).
AERO_AIRFOILS = {
    "wingbody": sorted(AIRCRAFT["wing"]["airfoils"]),
    "tail": [AIRCRAFT["tail"]["airfoil"]],
}


def check_grid(spec, key):
    """A grid {start, stop, step} of the aero tables must be a whole number of steps (the test
    perchpipe.aero.tables.grid_values applies when it builds the grid, in the same arithmetic)."""
    start, stop, step = float(spec["start"]), float(spec["stop"]), float(spec["step"])
    n = int(round((stop - start) / step)) + 1
    if n < 1 or abs(start + step * (n - 1) - stop) > 1e-9 * max(1.0, abs(stop)):
        raise ValueError(f"config {key}: grid {dict(spec)}: (stop - start) must be a whole number of steps")


def check_aero_config(cfg):
    """The database's airfoils must have polar jobs; grids must be whole numbers of steps."""
    for component, names in AERO_AIRFOILS.items():
        missing = [n for n in names if n not in cfg["airfoils"]]
        if missing:
            raise ValueError(
                f"aircraft {cfg['aircraft']}: airfoil(s) {missing} of the {component} have no entry in config airfoils"
            )
    for component, axes in (
        ("wingbody", ("alpha_deg", "incidence_deg", "flaperon_deg", "boom_deg")),
        ("tail", ("alpha_deg", "elevator_deg")),
    ):
        for axis in axes:
            check_grid(cfg["aero"][component][axis], f"aero.{component}.{axis}")
    check_grid(cfg["aero"]["section_alpha_deg"], "aero.section_alpha_deg")


def aero_cfg(wildcards):
    """Config slice of one component's table: shared solver keys plus that component's grid
    (the shard count is left out: it changes the job split, never a number)."""
    aero = config["aero"]
    shared = {k: v for k, v in aero.items() if k not in ("wingbody", "tail")}
    grid = {k: v for k, v in aero[wildcards.component].items() if k != "shards"}
    return perchpipe.tools.canonical.canonical({**shared, wildcards.component: grid})


def aero_geometry(wildcards):
    """Aircraft sections a component's table depends on: the tail always, the wing for the wing-body."""
    keys = ("wing", "tail") if wildcards.component == "wingbody" else ("tail",)
    return perchpipe.tools.canonical.canonical({k: AIRCRAFT[k] for k in keys})


def aero_polar_inputs(wildcards):
    """{airfoil key: polar artifact} of the airfoils a component lofts."""
    return {name: f"results/polars/{name}.parquet" for name in AERO_AIRFOILS[wildcards.component]}


def aero_shards(wildcards):
    return getattr(gather, f"aero_{wildcards.component}")(
        f"results/aero/shards/{wildcards.component}_{{scatteritem}}.parquet"
    )


def aero_figure_inputs(wildcards):
    return {c: f"results/aero/{c}.parquet" for c in AERO_FIGURES[wildcards.fig]}


def aircraft_slice(wildcards):
    return perchpipe.tools.canonical.canonical(AIRCRAFT)


# ---------------------------------------------------------------------------- simulation


def check_simulation_config(cfg):
    """simulation: t_start_s < t_end_s <= t_final_s and an output step that fits the run."""
    sim = cfg["simulation"]
    if not sim["t_start_s"] < sim["t_end_s"] <= sim["t_final_s"]:
        raise ValueError(
            "config simulation: need t_start_s < t_end_s <= t_final_s, got "
            f"{sim['t_start_s']}, {sim['t_end_s']}, {sim['t_final_s']}"
        )
    if sim["output_step_s"] > sim["t_final_s"]:
        raise ValueError(
            f"config simulation.output_step_s ({sim['output_step_s']}) exceeds t_final_s ({sim['t_final_s']})"
        )


# --- trajectory cases (TRAJECTORY_CASES: workflow/rules/trajectory.smk)
def trajectory_case_params(wildcards):
    """A trajectory job's case (rule params)."""
    return perchpipe.tools.canonical.canonical(vars(TRAJECTORY_CASES[wildcards.case]))


def trajectory_case_cfg(wildcards):
    """A trajectory job's settings: only what its solve depends on (rule params)."""
    # only what this case's solve depends on: adding a case to a sweep runs that case alone
    return perchpipe.tools.canonical.canonical(
        perchpipe.stages.trajectory.cases.case_settings(config["trajectories"], TRAJECTORY_CASES[wildcards.case])
    )


# --- the shooting cross-check (workflow/rules/crosscheck.smk)
def crosscheck_cases(cfg):
    """The cross-checked cases: every point-mass case and the listed aircraft cases (none when
    disabled); raises ValueError naming the key for an unknown or non-conventional case."""
    cc = cfg["trajectories"].get("crosscheck", {"enabled": False})
    if not cc.get("enabled", False):
        return []
    known = perchpipe.stages.trajectory.cases.cases(cfg["trajectories"])
    bad = [n for n in cc.get("aircraft_cases", []) if n not in known or known[n].kind != "conventional"]
    if bad:
        raise ValueError(
            f"config trajectories.crosscheck.aircraft_cases: {bad} are not conventional-aircraft cases of the study"
        )
    point_mass = [n for n, c in known.items() if c.kind == "point_mass"]
    return point_mass + [n for n in cc.get("aircraft_cases", []) if n not in point_mass]


def check_crosscheck(cfg):
    """trajectories.crosscheck.aircraft_cases must name conventional-aircraft cases of the study."""
    crosscheck_cases(cfg)


def crosscheck_inputs(wildcards):
    """The case's artifact; an aircraft case also the aero tables and the calibration (as rule trajectory)."""
    inputs = {"case": f"results/trajectories/{wildcards.case}.parquet"}
    if TRAJECTORY_CASES[wildcards.case].kind != "point_mass":
        inputs.update(
            wingbody="results/aero/wingbody.parquet",
            tail="results/aero/tail.parquet",
            calibration="results/calibration/parameters.parquet",
        )
    return inputs


def crosscheck_aircraft(wildcards):
    """The aircraft file's content for an aircraft case (a point-mass case does not read it)."""
    if TRAJECTORY_CASES[wildcards.case].kind == "point_mass":
        return {}
    return aircraft_slice(wildcards)
