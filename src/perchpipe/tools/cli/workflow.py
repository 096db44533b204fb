"""``perchpipe status``, ``perchpipe recover`` and ``perchpipe check``: the workflow commands.

* ``status`` prints, per rule, each output's state from ``snakemake --summary`` and what the
  summary does not show (:mod:`perchpipe.tools.workflow_state`): outputs missing from the plan,
  incomplete outputs, locks (stale or held by a live run), leftover temporary files and files
  no rule makes; then a verdict that says "up to date" only when all of these are clean.
* ``recover`` rebuilds lost and incomplete outputs by themselves (``snakemake <targets>``), after
  removing a stale lock and leftover temporary files, so that what is byte-identical to the lost
  file reruns nothing downstream; then it prints what is still out of date.
* ``update`` brings the whole workflow up to date in the same rounds, so that a job whose
  inputs come back byte-identical (after a new shard count, say) is not rerun.
* ``check`` runs the workflow's checks of the config (``snakemake --dry-run``) and prints the
  message, naming the file and line of a YAML error in a ``--configfile`` too.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path

from perchpipe.tools import workflow_state
from perchpipe.tools.cli.common import CommandFailed, UsageError
from perchpipe.tools.workflow_state import SummaryRow, WorkflowState

__all__ = ["add_commands", "cmd_check", "cmd_recover", "cmd_status", "cmd_update"]

#: Where Snakemake looks for the workflow when no --snakefile is given.
SNAKEFILES = ("Snakefile", "snakefile", "workflow/Snakefile", "workflow/snakefile")

STATES = ("up to date", "pending", "missing", "lost")

#: recover and update go one round per level of the graph they rebuild.
MAX_ROUNDS = 100


def _errors() -> tuple[type[Exception], type[Exception]]:
    return UsageError, CommandFailed


def _directory(text: str) -> Path:
    usage, _ = _errors()
    directory = Path(text).resolve()
    if not directory.is_dir():
        raise usage(f"{directory}: no such directory")
    if not any((directory / name).is_file() for name in SNAKEFILES):
        raise usage(f"{directory}: no Snakefile here (looked for {', '.join(SNAKEFILES)}); use --directory")
    return directory


def _extra(args: argparse.Namespace) -> list[str]:
    extra = list(getattr(args, "snakemake_args", None) or [])
    return extra[1:] if extra and extra[0] == "--" else extra


def snakemake_error(stderr: str) -> str:
    """The most telling lines of a failed Snakemake run's stderr (its error block)."""
    lines = stderr.splitlines()
    for index, line in enumerate(lines):  # e.g. "WorkflowError:" or "ConfigError in file ...:"
        if re.match(r"[A-Za-z_.]*(Error|Exception)\b", line):
            block = [line.strip()]
            for more in lines[index + 1 :]:  # the message runs to the next blank line or traceback
                if not more.strip() or more.strip().startswith('File "'):
                    break
                block.append(more.strip())
            text = " ".join(block)
            return text if len(text) <= 600 else text[:597] + "..."
    rest = [line.strip() for line in lines if line.strip()]
    return rest[-1] if rest else "no message"


def _run(directory: Path, *args: str, capture: bool = True) -> subprocess.CompletedProcess[str]:
    _, failed = _errors()
    command = [sys.executable, "-m", "snakemake", *args]
    try:
        return subprocess.run(command, cwd=directory, capture_output=capture, text=True, stdin=subprocess.DEVNULL)
    except OSError as exc:
        raise failed(f"cannot run {sys.executable} -m snakemake: {exc}") from None


def _summary(directory: Path, extra: Sequence[str]) -> list[SummaryRow]:
    _, failed = _errors()
    proc = _run(directory, "--summary", *extra)
    if proc.returncode != 0:
        raise failed(f"snakemake --summary failed (exit {proc.returncode}): {snakemake_error(proc.stderr)}")
    try:
        return workflow_state.parse_summary(proc.stdout)
    except ValueError as exc:
        raise failed(str(exc)) from None


def _print_rules(rows: Sequence[SummaryRow], brief: bool) -> None:
    by_rule: dict[str, list[SummaryRow]] = {}
    for row in rows:
        by_rule.setdefault(row.rule, []).append(row)
    for rule, outputs in by_rule.items():
        counts = {s: sum(r.state == s for r in outputs) for s in STATES}
        tally = ", ".join(f"{n} {s}" for s, n in counts.items() if n)
        print(f"rule {rule} ({len(outputs)} output{'s' if len(outputs) != 1 else ''}: {tally})")
        if brief:
            continue
        for row in outputs:
            reason = f"  ({row.status})" if row.state == "pending" else ""
            if row.state == "lost":
                reason = "  (missing, and the plan does not rebuild it: its consumers are up to date)"
            print(f"  {row.state:<10}  {row.output_file}{reason}")


def _print_extras(state: WorkflowState) -> None:
    def block(title: str, items: Sequence[str]) -> None:
        if items:
            print(title)
            for item in items:
                print(f"  {item}")

    block("incomplete (a killed job's output; the next run reruns it, profile rerun-incomplete):", state.incomplete)
    if state.locks:
        if state.live_pids:
            owner = (
                f"held by a live Snakemake process here (pid {', '.join(map(str, state.live_pids))}); do not --unlock"
            )
        else:
            owner = "stale: no Snakemake process runs here (a killed run left it); `perchpipe recover` removes it"
        block(f"lock ({owner}):", state.locks)
    block(
        "temporary files of interrupted writes (never read by a rule; `perchpipe recover` removes them):",
        state.temporary,
    )
    block("files under results/ that no rule of the plan makes (an earlier config's outputs?):", state.untracked)


def verdict(state: WorkflowState) -> str:
    """One line: ``up to date`` only when every output is, and nothing was killed or left."""
    rows = state.rows
    if state.live_pids:
        pids = ", ".join(map(str, state.live_pids))
        return f"verdict: a Snakemake run is live here (pid {pids}); its outputs are changing"
    if not rows:
        return "verdict: the workflow has no outputs"
    if state.up_to_date:
        note = f"; {len(state.untracked)} file(s) under results/ that no rule makes" if state.untracked else ""
        rules = len({r.rule for r in rows})
        return f"verdict: up to date ({len(rows)} outputs of {rules} rules{note})"
    parts = []
    pending = [r for r in rows if r.state in ("pending", "missing")]
    if pending:
        missing = sum(r.state == "missing" for r in pending)
        rules = sorted({r.rule for r in pending})
        parts.append(
            f"{len(pending)} of {len(rows)} outputs need a run{f' ({missing} missing)' if missing else ''} "
            f"in rule{'s' if len(rules) != 1 else ''} {', '.join(rules)}"
        )
    if state.lost:
        parts.append(f"{len(state.lost)} output(s) lost (missing from the plan)")
    if state.incomplete:
        parts.append(f"{len(state.incomplete)} incomplete")
    if state.stale_locks:
        parts.append("a stale lock")
    if state.temporary:
        parts.append(f"{len(state.temporary)} temporary file(s) of interrupted writes")
    advice = (
        "run `perchpipe recover` (rebuilds only what was lost, then shows what else is out of date)"
        if state.lost
        or state.incomplete
        or state.stale_locks
        or state.temporary
        or any(r.state == "missing" for r in rows)
        else "run `snakemake` to update"
    )
    return f"verdict: {'; '.join(parts)}; {advice}"


def cmd_status(args: argparse.Namespace) -> int:
    """``perchpipe status``: per rule, which outputs are up to date; then what the summary hides."""
    directory = _directory(args.directory)
    extra = _extra(args)
    rows = _summary(directory, extra)
    state = workflow_state.inspect(directory, rows)
    _print_rules(rows, args.brief)
    _print_extras(state)
    print(verdict(state))
    return 0


def _plan(directory: Path, extra: Sequence[str], targets: Sequence[str] = ()) -> list[workflow_state.PlannedJob]:
    _, failed = _errors()
    proc = _run(directory, "--dry-run", *extra, *(("--", *targets) if targets else ()))
    if proc.returncode != 0:
        raise failed(f"snakemake --dry-run failed: {snakemake_error(proc.stderr)}")
    return workflow_state.parse_dry_run(proc.stdout)


def _build(directory: Path, extra: Sequence[str], jobs: int, targets: Sequence[str], label: str) -> None:
    _, failed = _errors()
    print(f"{label}: {len(targets)} output(s): {', '.join(targets)}", flush=True)
    proc = _run(directory, f"-j{jobs}", *extra, "--", *targets, capture=False)
    if proc.returncode != 0:
        raise failed(f"snakemake exited {proc.returncode} while building {', '.join(targets)}")


def _clear_leftovers(directory: Path, state: WorkflowState, extra: Sequence[str]) -> None:
    """Refuse a live run; remove a stale lock and the temporary files of interrupted writes."""
    usage, failed = _errors()
    if state.live_pids:
        raise usage(
            f"a Snakemake run is live in {directory} (pid {', '.join(map(str, state.live_pids))}): "
            "wait for it or stop it first; nothing was changed"
        )
    if state.locks:
        proc = _run(directory, "--unlock", *extra)
        if proc.returncode != 0:
            raise failed(f"snakemake --unlock failed: {snakemake_error(proc.stderr)}")
        print(f"removed the stale lock of a killed run ({', '.join(state.locks)})")
    for rel in state.temporary:
        (directory / rel).unlink(missing_ok=True)
        print(f"removed {rel} (a temporary file of an interrupted write)")


def cmd_recover(args: argparse.Namespace) -> int:
    """``perchpipe recover``: after a kill or a lost file, rebuild only what was lost, upstream first."""
    _, failed = _errors()
    directory, extra = _directory(args.directory), _extra(args)
    state = workflow_state.inspect(directory, _summary(directory, extra))
    if not args.dry_run:
        _clear_leftovers(directory, state, extra)
    targets = workflow_state.recovery_targets(state)
    if not targets:
        print("nothing lost: no missing or incomplete output")
    elif args.dry_run:
        print(f"would rebuild {len(targets)} lost or incomplete output(s) by themselves: {', '.join(targets)}")
        return 0
    rebuilt = False
    for round_ in range(1, MAX_ROUNDS + 1):
        if not targets:
            break
        ready = workflow_state.independent_targets(_plan(directory, extra, targets), targets) or targets
        _build(directory, extra, args.jobs, ready, f"round {round_}: rebuilding by themselves")
        state, rebuilt = workflow_state.inspect(directory, _summary(directory, extra)), True
        targets = workflow_state.recovery_targets(state)
        if set(targets) & set(ready):
            raise failed(f"still missing after a successful rebuild: {', '.join(sorted(set(targets) & set(ready)))}")
    if not rebuilt:  # the lock and the temporary files may be gone
        state = workflow_state.inspect(directory, _summary(directory, extra))
    print(verdict(state))
    return 0


#: Options that would force the same jobs in every round of ``perchpipe update``.
FORCING = ("-F", "--forceall", "-R", "--forcerun", "-f", "--force", "-U", "--until", "-O", "--omit-from")


def cmd_update(args: argparse.Namespace) -> int:
    """``perchpipe update``: bring the workflow up to date stage by stage (see add_commands)."""
    usage, failed = _errors()
    directory, extra = _directory(args.directory), _extra(args)
    if any(x.split("=")[0] in FORCING for x in extra):
        raise usage(f"perchpipe update reruns only what is out of date; run snakemake itself for {', '.join(FORCING)}")
    _clear_leftovers(directory, workflow_state.inspect(directory, _summary(directory, extra)), extra)
    previous: set[str] = set()
    for round_ in range(1, MAX_ROUNDS + 1):
        plan = [job for job in _plan(directory, extra) if job.outputs]
        if not plan:
            break
        ready = [job.outputs[0] for job in plan if not job.waits_for_another_job]
        if not ready or set(ready) == previous:
            raise failed(f"no progress in round {round_}: the plan still holds {', '.join(j.outputs[0] for j in plan)}")
        _build(
            directory, extra, args.jobs, ready, f"round {round_}: jobs out of date by themselves ({len(plan)} planned)"
        )
        previous = set(ready)
    print(verdict(workflow_state.inspect(directory, _summary(directory, extra))))
    return 0


def cmd_check(args: argparse.Namespace) -> int:
    """``perchpipe check``: the config checks of the workflow, without running a job."""
    from perchpipe.tools.preflight import check_config_files

    usage, _ = _errors()
    directory = _directory(args.directory)
    configfiles = [str(Path(f)) for f in args.configfile or []]
    for f in configfiles:
        if not Path(f).is_file():
            raise usage(f"--configfile {f}: no such file")
    try:  # a --configfile that Snakemake cannot parse fails before the workflow's own checks
        check_config_files([directory / "config" / "config.yaml", *(Path(f) for f in configfiles)])
    except ValueError as exc:
        raise usage(str(exc)) from None
    options = [x for f in configfiles for x in ("--configfile", str(Path(f).resolve()))]
    proc = _run(directory, "--dry-run", "--quiet", "rules", *options, *_extra(args))
    if proc.returncode != 0:
        raise usage(snakemake_error(proc.stderr + "\n" + proc.stdout))
    print("config checks passed: schema, strict types, the files the config names, the aircraft file")
    return 0


#: Each workflow command: help line, description, whether it takes --jobs, and its own options.
_COMMANDS: dict[str, tuple[str, str, bool]] = {
    "status": (
        "which workflow outputs are up to date, and what a kill left behind",
        "Run 'snakemake --summary' in the workflow directory and print, per rule, each output and whether it is up "
        "to date, pending (Snakemake would remake it, with its reason), missing, or lost (missing, and the plan "
        "does not rebuild it); then incomplete outputs, locks, temporary files of interrupted writes and files "
        "under results/ that no rule makes; then a one-line verdict.",
        False,
    ),
    "recover": (
        "after a kill or a deleted file: rebuild only what was lost",
        "Refuse if a Snakemake run is live here; otherwise remove a stale lock and temporary files of interrupted "
        "writes, rebuild every missing or incomplete output by itself, upstream first ('snakemake <files>', so "
        "that a rebuilt file identical to the lost one reruns nothing downstream), and print what is still out "
        "of date.",
        True,
    ),
    "update": (
        "bring the workflow up to date stage by stage: what comes back identical reruns nothing",
        "Like 'snakemake', but in rounds: each round runs only the jobs that are out of date for a reason of "
        "their own (a missing output, changed params, code or input set, a changed input), then plans again. A "
        "job whose inputs were rebuilt byte-identical (a new shard count, a rebuilt table) then drops out of the "
        "plan instead of rerunning, as it would in one plain run. Costs a plan per round and no overlap of jobs "
        "across rounds. Removes a stale lock first.",
        True,
    ),
    "check": (
        "check the config and every file it names, without running a job",
        "Read config/config.yaml and each --configfile strictly (a YAML syntax error or a duplicate key names the "
        "file and line), then let the workflow validate the merged config: the schema with strict types, every "
        "file it names, the aircraft file. Prints the first problem and exits 2.",
        False,
    ),
}


def add_commands(sub: argparse._SubParsersAction, argtype_jobs: object) -> None:
    """Register ``status``, ``recover``, ``update`` and ``check`` on the ``perchpipe`` subparsers."""
    functions = {"status": cmd_status, "recover": cmd_recover, "update": cmd_update, "check": cmd_check}
    parsers = {}
    for name, (help_text, description, jobs) in _COMMANDS.items():
        parser = sub.add_parser(
            name, help=help_text, description=description + " Arguments after '--' go to snakemake."
        )
        parser.add_argument(
            "--directory", "-d", default=".", metavar="DIR", help="workflow directory (default: the current one)"
        )
        if jobs:
            parser.add_argument(
                "--jobs", "-j", type=argtype_jobs, default=2, metavar="N", help="parallel jobs (default 2)"
            )
        parsers[name] = parser
    parsers["status"].add_argument(
        "--brief", action="store_true", help="only the per-rule counts, the extras and the verdict"
    )
    parsers["recover"].add_argument(
        "--dry-run", "-n", action="store_true", help="say what would be done, change nothing"
    )
    parsers["check"].add_argument(
        "--configfile", action="append", metavar="FILE", help="a config file merged over config.yaml"
    )
    for name, parser in parsers.items():  # the remainder last, after every option
        parser.add_argument("snakemake_args", nargs=argparse.REMAINDER, help=argparse.SUPPRESS)
        parser.set_defaults(func=functions[name])
