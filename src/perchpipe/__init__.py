"""perchpipe: reproduce Wickenheiser's morphing-aircraft perching dissertation as a Snakemake pipeline."""

# Imported at Snakemake parse time (and by every artifact writer, which records __version__ as
# `perchpipe_version`): only the standard library here, nothing of the scientific stack.
from importlib.metadata import PackageNotFoundError, version

# Same string as [tool.setuptools_scm] fallback_version in pyproject.toml: the version of a
# checkout that is not installed (e.g. src/ put on sys.path by hand) or has no git metadata.
_FALLBACK_VERSION = "0.1.0.dev0"

try:
    # set at install time by setuptools-scm from `git describe`; an editable install keeps the
    # version of the commit it was installed at until it is reinstalled (`make venv`)
    __version__ = version("perchpipe")
except PackageNotFoundError:
    __version__ = _FALLBACK_VERSION

del PackageNotFoundError, version
