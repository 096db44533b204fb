# Included first, before `configfile:`: puts perchpipe on the path and reads every config file
# strictly, so that a YAML syntax error or a duplicate key stops the workflow with the file and
# line named (Snakemake's own loader names neither, and keeps the last of two equal keys).
# After `configfile:` and `validate()`, the Snakefile calls check_config_strict(config). No rules.

import os
import sys
from pathlib import Path

# Work from a plain checkout too: put <repo>/src first on the path of this process and, through
# PYTHONPATH (set here, not required from the user), of every job it starts, ahead of any
# installed copy of perchpipe.
_SRC = Path(workflow.basedir) / "src"
if (_SRC / "perchpipe" / "__init__.py").is_file():
    sys.path.insert(0, str(_SRC))
    os.environ.update(PYTHONPATH=os.pathsep.join(p for p in (str(_SRC), os.getenv("PYTHONPATH", "")) if p))

import perchpipe.tools.preflight
from perchpipe.tools.strict_yaml import load_yaml as _load_yaml

CONFIG_SCHEMA = Path(workflow.basedir) / "workflow" / "schemas" / "config.schema.yaml"

# config/config.yaml and every --configfile (Snakemake has parsed the latter already; a syntax
# error there stops it before this file with its own message: `perchpipe check` names the line)
perchpipe.tools.preflight.check_config_files(["config/config.yaml", *workflow.config_settings.configfiles])


def check_config_strict(cfg):
    """The schema again with strict types (4.0 is no integer), every error at once; then every
    file the config names (schema key x-perchpipe-file) and every NeuralFoil airfoil name."""
    perchpipe.tools.preflight.check_config(cfg, _load_yaml(CONFIG_SCHEMA), base_dir=Path.cwd())
