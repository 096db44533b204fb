# Helpers shared by every stage: config slices, code hashes, input functions. No rules here.
#
# How reruns are decided (see also profiles/default/config.yaml):
#   * every job gets, as `params.cfg`, exactly the config slice it uses, in canonical form
#     (perchpipe.io.canonical: keys sorted, every number a float), so only a real change of a
#     value it uses changes the params Snakemake records, and reruns it;
#   * every job gets, as `params.code`, a content hash of the perchpipe modules it runs plus its
#     adapter script, so a real code edit reruns the stage and a `touch` (or a git checkout that
#     leaves the bytes alone) reruns nothing.

import os
import sys
from pathlib import Path

# Work from a plain checkout too: put <repo>/src first on the path of this process and, through
# PYTHONPATH (set here, not required from the user), of every job it starts, ahead of any
# installed copy of perchpipe.
_SRC = Path(workflow.basedir) / "src"
if (_SRC / "perchpipe" / "__init__.py").is_file():
    sys.path.insert(0, str(_SRC))
    os.environ.update(
        PYTHONPATH=os.pathsep.join(p for p in (str(_SRC), os.getenv("PYTHONPATH", "")) if p)
    )

import perchpipe.io

SCRIPTS = Path(workflow.basedir) / "workflow" / "scripts"

# Code hash per rule name, filled in by the stage files.
CODE_HASH = {}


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
    return perchpipe.io.canonical({key: source[key] for key in keys})


def code_hash(modules, adapter):
    """Content hash of the perchpipe `modules` a rule runs and of its adapter script."""
    return perchpipe.io.code_hash(modules, extra_files=[SCRIPTS / adapter])


def check_config(cfg):
    """Cross-field checks the JSON schema cannot express; fail before any job runs."""
    sweep = cfg["wing_study"]["sweep_a"]
    if sweep["stop"] < sweep["start"]:
        raise ValueError(
            f"config wing_study.sweep_a: stop ({sweep['stop']}) is below start ({sweep['start']})"
        )


# ---------------------------------------------------------------------------- wing study


def wing_study_cfg(wildcards):
    """Config slice of one wing-study product (see WING_STUDY_KEYS in wing_study.smk)."""
    return config_slice(*WING_STUDY_KEYS[wildcards.product], section="wing_study")


def wing_figure_inputs(wildcards):
    """Named Parquet inputs of one wing-study figure: {product: path}."""
    return {
        product: f"results/wing_study/{product}.parquet"
        for product in WING_FIGURES[wildcards.fig]
    }
