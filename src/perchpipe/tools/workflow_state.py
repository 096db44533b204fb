"""The state of a workflow directory, beyond what ``snakemake --summary`` says, and its recovery.

``snakemake --summary`` lists every output with its status and plan, but it does not show

* **outputs missing from the plan**: Snakemake does not rebuild a lost intermediate whose
  consumers are up to date (status ``missing``, plan ``no update``), so the file a user opens is
  gone while the plan looks clean;
* **incomplete outputs**: the markers Snakemake leaves in ``.snakemake/incomplete`` for jobs that
  were killed (the profile's ``rerun-incomplete`` reruns them);
* **locks** left by a killed run, and whether a Snakemake process is still live in the directory
  (removing the lock of a live run with ``--unlock`` breaks that run);
* **leftover temporary files** of :func:`perchpipe.tools.io.atomic_path` writes that a kill cut short,
  and **files under results/ that no rule makes** (stale outputs of an earlier config).

:func:`inspect` gathers all of this; :func:`recovery_targets` names the outputs that a recovery
rebuilds *by themselves* (``snakemake <targets>``): a lost output rebuilt alone is byte-identical
to the lost one when its inputs are unchanged, so its consumers are not rerun (mtime refined by
checksum), whereas a plain ``snakemake`` plans every job downstream of it before it knows the
rebuilt bytes. The same holds between two lost files, one upstream of the other, so a recovery
goes in rounds: :func:`independent_targets` picks the targets whose jobs need no other job of the
plan (read from a dry run, :func:`parse_dry_run`), and the rest wait for the next round.
"""

from __future__ import annotations

import base64
import dataclasses
import os
from collections.abc import Iterable, Sequence
from pathlib import Path

__all__ = [
    "SummaryRow",
    "WorkflowState",
    "incomplete_outputs",
    "inspect",
    "leftover_temporary_files",
    "live_snakemake_pids",
    "lock_files",
    "PlannedJob",
    "independent_targets",
    "parse_dry_run",
    "parse_summary",
    "recovery_targets",
    "untracked_results",
]


@dataclasses.dataclass(frozen=True)
class SummaryRow:
    """One output of ``snakemake --summary``."""

    output_file: str
    rule: str
    status: str
    plan: str
    log_files: tuple[str, ...] = ()

    @property
    def up_to_date(self) -> bool:
        return self.plan == "no update"

    @property
    def missing(self) -> bool:
        return self.status == "missing"

    @property
    def state(self) -> str:
        """``up to date``, ``pending``, ``missing`` (to be rebuilt) or ``lost`` (missing, and the
        plan does not rebuild it)."""
        if self.missing:
            return "lost" if self.up_to_date else "missing"
        return "up to date" if self.up_to_date else "pending"


def parse_summary(text: str) -> list[SummaryRow]:
    """Rows of the tab-separated table printed by ``snakemake --summary``.

    The header row starts with ``output_file`` and holds ``rule``, ``status`` and ``plan``
    columns; raises ``ValueError`` if there is no such table.
    """
    lines = [line.split("\t") for line in text.splitlines() if "\t" in line]
    header_at = next((i for i, row in enumerate(lines) if row and row[0] == "output_file"), None)
    if header_at is None:
        raise ValueError("no 'output_file' table in the snakemake --summary output")
    header = [h.strip() for h in lines[header_at]]
    try:
        i_rule, i_status, i_plan = (header.index(k) for k in ("rule", "status", "plan"))
    except ValueError:
        raise ValueError(f"unexpected snakemake --summary columns: {header}") from None
    i_log = header.index("log-file(s)") if "log-file(s)" in header else None
    rows = []
    for row in lines[header_at + 1 :]:
        if len(row) < len(header):
            continue
        logs = () if i_log is None else tuple(f for f in row[i_log].strip().split(",") if f.strip() not in ("", "-"))
        rows.append(
            SummaryRow(
                row[0], row[i_rule].strip(), row[i_status].strip(), row[i_plan].strip(), tuple(f.strip() for f in logs)
            )
        )
    return rows


def incomplete_outputs(directory: Path | str) -> list[str]:
    """Outputs that Snakemake marked incomplete (its job started and never finished), from the
    markers in ``.snakemake/incomplete`` (file names are the url-safe base64 of the path, split
    into ``@``-prefixed directories when longer than a file name may be)."""
    root = Path(directory) / ".snakemake" / "incomplete"
    if not root.is_dir():
        return []
    found = []
    for marker in sorted(p for p in root.rglob("*") if p.is_file()):
        if marker.name == "migration_underway":
            continue
        encoded = "".join(part.lstrip("@") for part in marker.relative_to(root).parts)
        try:
            found.append(base64.urlsafe_b64decode(encoded.encode()).decode())
        except (ValueError, UnicodeDecodeError):
            continue
    return found


def lock_files(directory: Path | str) -> list[Path]:
    """The lock files in ``.snakemake/locks`` (a run holds them while it is live)."""
    root = Path(directory) / ".snakemake" / "locks"
    return sorted(root.glob("*.lock")) if root.is_dir() else []


def live_snakemake_pids(directory: Path | str, *, exclude: Iterable[int] = ()) -> list[int]:
    """Processes (Linux ``/proc``) whose working directory is ``directory`` and whose command
    line mentions snakemake: a live run, or one of its jobs. Empty where ``/proc`` is absent."""
    target = Path(directory).resolve()
    skip = {os.getpid(), *exclude}
    pids = []
    proc = Path("/proc")
    if not proc.is_dir():
        return []
    for entry in proc.iterdir():
        if not entry.name.isdigit() or int(entry.name) in skip:
            continue
        try:
            cwd = Path(os.readlink(entry / "cwd"))
            cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if cwd == target and "snakemake" in cmdline:
            pids.append(int(entry.name))
    return sorted(pids)


def leftover_temporary_files(directory: Path | str, results: str = "results") -> list[str]:
    """Temporary files of atomic writes (``.<name>.<random>.tmp<suffix>``) under ``results``:
    what a killed job leaves; never read by any rule."""
    root = Path(directory)
    base = root / results
    if not base.is_dir():
        return []
    return sorted(str(p.relative_to(root)) for p in base.rglob(".*.tmp*") if p.is_file())


def untracked_results(
    directory: Path | str,
    rows: Sequence[SummaryRow],
    results: str = "results",
    *,
    ignore: Sequence[str] = ("report.html",),
) -> list[str]:
    """Files under ``results`` that are neither an output nor a log of the plan (``rows``), nor a
    leftover temporary file, nor in ``ignore``: outputs of an earlier config, which no rule
    refreshes any more."""
    root = Path(directory)
    base = root / results
    if not base.is_dir():
        return []
    known = {row.output_file for row in rows} | {log for row in rows for log in row.log_files}
    known |= {f"{results}/{name}" for name in ignore}
    temporary = set(leftover_temporary_files(root, results))
    found = []
    for path in sorted(base.rglob("*")):
        rel = str(path.relative_to(root))
        if path.is_file() and rel not in known and rel not in temporary and not rel.startswith(f"{results}/logs/"):
            found.append(rel)
    return found


@dataclasses.dataclass(frozen=True)
class WorkflowState:
    """Everything :func:`inspect` found in a workflow directory."""

    rows: tuple[SummaryRow, ...]
    incomplete: tuple[str, ...]
    locks: tuple[str, ...]
    live_pids: tuple[int, ...]
    temporary: tuple[str, ...]
    untracked: tuple[str, ...]

    @property
    def lost(self) -> list[SummaryRow]:
        """Outputs missing from the plan: missing, and not rebuilt by a plain ``snakemake``."""
        return [r for r in self.rows if r.state == "lost"]

    @property
    def stale_locks(self) -> bool:
        return bool(self.locks) and not self.live_pids

    @property
    def up_to_date(self) -> bool:
        return (
            all(r.state == "up to date" for r in self.rows)
            and not self.incomplete
            and not self.locks
            and not self.temporary
        )


def inspect(directory: Path | str, rows: Sequence[SummaryRow], *, exclude_pids: Iterable[int] = ()) -> WorkflowState:
    """The :class:`WorkflowState` of ``directory`` given its ``snakemake --summary`` rows."""
    locks = lock_files(directory)
    return WorkflowState(
        rows=tuple(rows),
        incomplete=tuple(incomplete_outputs(directory)),
        locks=tuple(str(p.relative_to(directory)) for p in locks),
        live_pids=tuple(live_snakemake_pids(directory, exclude=exclude_pids)) if locks else (),
        temporary=tuple(leftover_temporary_files(directory)),
        untracked=tuple(untracked_results(directory, rows)),
    )


def recovery_targets(state: WorkflowState) -> list[str]:
    """The outputs a recovery rebuilds by themselves first: every missing output (lost or
    planned) and every output marked incomplete, in the plan's order."""
    wanted = {r.output_file for r in state.rows if r.missing} | set(state.incomplete)
    ordered = [r.output_file for r in state.rows if r.output_file in wanted]
    return ordered + sorted(wanted - set(ordered))


@dataclasses.dataclass(frozen=True)
class PlannedJob:
    """One job of a ``snakemake --dry-run``: its rule, outputs and reason."""

    rule: str
    outputs: tuple[str, ...]
    reason: str

    @property
    def waits_for_another_job(self) -> bool:
        """Whether it runs (also) because a job upstream of it runs."""
        return "updated by another job" in self.reason


def parse_dry_run(text: str) -> list[PlannedJob]:
    """The jobs a ``snakemake --dry-run`` prints (blocks starting ``rule X:``/``localrule X:``,
    with ``output:`` and ``reason:`` lines)."""
    jobs: list[PlannedJob] = []
    rule: str | None = None
    outputs: tuple[str, ...] = ()
    reason = ""

    def flush() -> None:
        if rule is not None:
            jobs.append(PlannedJob(rule, outputs, reason))

    for line in text.splitlines():
        head = line.split()
        if (
            len(head) == 2
            and head[0] in ("rule", "localrule", "checkpoint")
            and line.endswith(":")
            and not line[0].isspace()
        ):
            flush()
            rule, outputs, reason = head[1].rstrip(":"), (), ""
        elif rule is not None and line.startswith("    output: "):
            outputs = tuple(f.strip() for f in line.split(":", 1)[1].split(","))
        elif rule is not None and line.startswith("    reason: "):
            reason = line.split(":", 1)[1].strip()
    flush()
    return jobs


def independent_targets(jobs: Sequence[PlannedJob], targets: Sequence[str]) -> list[str]:
    """The ``targets`` whose jobs in the plan ``jobs`` do not wait for another job: what one
    round of a recovery rebuilds. Targets the plan does not make are left out."""
    ready = {out for job in jobs if not job.waits_for_another_job for out in job.outputs}
    return [t for t in targets if t in ready]
