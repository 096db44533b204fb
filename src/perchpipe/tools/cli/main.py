"""The ``perchpipe`` command: inspect artifacts, run one lifting-line analysis, report workflow status.

Subcommands (``perchpipe -h``, ``perchpipe <command> -h``): ``show`` (:mod:`perchpipe.tools.cli.show`),
``wing`` (:mod:`perchpipe.tools.cli.wing`) and the workflow commands ``status``, ``recover``,
``update``, ``check`` (:mod:`perchpipe.tools.cli.workflow`). All logic lives in the library;
these modules parse arguments, call it and format the answer.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from perchpipe import __version__
from perchpipe.tools.cli import show, wing
from perchpipe.tools.cli.common import (
    EXIT_FAILURE,
    EXIT_USAGE,
    PROG,
    CommandFailed,
    UsageError,
    _argtype,
    _one_line,
    _Parser,
    _positive_int,
)
from perchpipe.tools.cli.workflow import add_commands

__all__ = ["build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    """The ``perchpipe`` argument parser with its three subcommands."""
    parser = _Parser(
        prog=PROG,
        description="perchpipe: inspect pipeline artifacts, run one lifting-line analysis, "
        "and report which workflow stages are up to date.",
        epilog=f"Run '{PROG} COMMAND -h' for the options of a command.",
    )
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the Python traceback of an unexpected error")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    show.add_parser(sub)
    wing.add_parser(sub)
    add_commands(sub, _argtype(_positive_int, "jobs"))
    return parser


def _fail(message: str, status: int) -> int:
    print(f"{PROG}: error: {_one_line(message)}", file=sys.stderr)
    return status


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``perchpipe`` script; returns the exit status."""
    parser = build_parser()
    args: argparse.Namespace | None = None
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help()
            return EXIT_USAGE
        return int(args.func(args))
    except SystemExit as exc:  # -h, --version
        return exc.code if isinstance(exc.code, int) else 0
    except UsageError as exc:
        return _fail(str(exc), EXIT_USAGE)
    except CommandFailed as exc:
        return _fail(str(exc), EXIT_FAILURE)
    except KeyboardInterrupt:
        return _fail("interrupted", 130)
    except BrokenPipeError:  # e.g. `perchpipe show ... | head`
        sys.stderr.close()
        return EXIT_FAILURE
    except Exception as exc:
        if args is not None and args.debug:
            raise
        return _fail(f"unexpected {type(exc).__name__}: {exc} (rerun with --debug for the traceback)", EXIT_FAILURE)
