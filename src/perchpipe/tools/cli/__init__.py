"""The ``perchpipe`` command (console script ``perchpipe.tools.cli:main``): show, wing, workflow commands.

:mod:`~perchpipe.tools.cli.main` holds the parser and the entry point, :mod:`~perchpipe.tools.cli.show`
and :mod:`~perchpipe.tools.cli.wing` one command each, :mod:`~perchpipe.tools.cli.workflow` the
workflow commands (status, recover, update, check), :mod:`~perchpipe.tools.cli.common` the errors
and value parsers they share.
"""

from perchpipe.tools.cli.common import CommandFailed, UsageError
from perchpipe.tools.cli.main import build_parser, main
from perchpipe.tools.workflow_state import SummaryRow, parse_summary

__all__ = ["CommandFailed", "SummaryRow", "UsageError", "build_parser", "main", "parse_summary"]
