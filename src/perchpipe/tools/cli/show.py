"""``perchpipe show FILE.parquet [--rows N] [--json]``: an artifact's schema, provenance record and first rows.

Reads a perchpipe Parquet artifact (:func:`perchpipe.tools.io.read_parquet`); the code hash comes
from the artifact or, failing that, from Snakemake's record of the job that wrote it.
"""

from __future__ import annotations

import argparse
import base64
import json
import os
import re
import shutil
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from perchpipe import __version__
from perchpipe.tools.cli.common import PROG, _argtype, _non_negative_int, _read_artifact

#: In text mode, lists in ``extra`` longer than this are cut, and so are strings longer than
#: :data:`_MAX_STRING` and an ``extra`` block longer than :data:`_MAX_EXTRA_LINES` lines.
_MAX_LIST_ITEMS = 3
_MAX_STRING = 200
_MAX_EXTRA_LINES = 60
_CODE_HASH_RE = re.compile(r"^'([0-9a-f]{16})'$")


def _yaml_dump(obj: Any) -> str:
    """YAML text of metadata: block mappings, lists of scalars on one line."""
    import yaml

    class Dumper(yaml.SafeDumper):
        pass

    def represent_list(dumper: yaml.SafeDumper, data: list[Any]) -> Any:
        flow = all(not isinstance(v, (dict, list)) for v in data)
        return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)

    Dumper.add_representer(list, represent_list)
    return yaml.dump(obj, Dumper=Dumper, sort_keys=False, default_flow_style=False, width=100, allow_unicode=True)


def _abbreviate(obj: Any) -> tuple[Any, bool]:
    """Shorten long lists and strings of ``obj`` for display; return (shortened, anything cut)."""
    if isinstance(obj, dict):
        out, cut = {}, False
        for key, value in obj.items():
            out[key], c = _abbreviate(value)
            cut = cut or c
        return out, cut
    if isinstance(obj, list):
        items = [_abbreviate(v) for v in obj[:_MAX_LIST_ITEMS]]
        cut = any(c for _, c in items) or len(obj) > _MAX_LIST_ITEMS
        shown = [v for v, _ in items]
        if len(obj) > _MAX_LIST_ITEMS:
            shown.append(f"... {len(obj) - _MAX_LIST_ITEMS} more of {len(obj)}")
        return shown, cut
    if isinstance(obj, str) and len(obj) > _MAX_STRING:
        return obj[:_MAX_STRING] + f"... ({len(obj)} characters)", True
    return obj, False


def _indent(text: str, prefix: str = "  ") -> str:
    return "".join(prefix + line if line.strip() else line for line in text.splitlines(keepends=True))


def _snakemake_code_hash(path: Path) -> dict[str, Any] | None:
    """Code hash of the job that made ``path``, from Snakemake's job record (best effort).

    perchpipe passes each rule a content hash of its code as ``params.code`` (16 hex digits);
    Snakemake keeps the params of the job that wrote an output in
    ``<workdir>/.snakemake/metadata/<urlsafe base64 of the path>``. Returns ``None`` when there
    is no such record or it holds no single code hash.
    """
    resolved = path.resolve()
    for workdir in resolved.parents:
        metadata = workdir / ".snakemake" / "metadata"
        if not metadata.is_dir():
            continue
        rel = os.path.relpath(resolved, workdir)
        record = metadata / base64.urlsafe_b64encode(rel.encode()).decode()
        try:
            data = json.loads(record.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
        params = data.get("params") or []
        hashes = [m.group(1) for p in params if isinstance(p, str) and (m := _CODE_HASH_RE.match(p))]
        if len(hashes) != 1:
            return None
        info: dict[str, Any] = {"code_hash": hashes[0], "rule": data.get("rule"), "record": str(record)}
        try:
            endtime = float(data.get("endtime"))
            info["stale"] = resolved.stat().st_mtime > endtime + 2.0  # rewritten after the job
        except (TypeError, ValueError, OSError):
            info["stale"] = None
        return info
    return None


def _code_hash(meta: Mapping[str, Any], path: Path) -> tuple[str | None, str]:
    """(code hash, where it came from): the artifact's record, else Snakemake's job record."""
    extra = meta.get("extra") if isinstance(meta.get("extra"), Mapping) else {}
    for where, source in (("artifact metadata", meta), ("artifact metadata (extra)", extra)):
        if isinstance(source.get("code_hash"), str):
            return source["code_hash"], where
    info = _snakemake_code_hash(path)
    if info is None:
        return None, "not recorded in the artifact (and no Snakemake job record found)"
    where = f"Snakemake job record of rule {info['rule']} (params.code; the artifact does not store it)"
    if info.get("stale"):
        where += "; the file was modified after that job, so the record may not describe it"
    return info["code_hash"], where


def cmd_show(args: argparse.Namespace) -> int:
    """``perchpipe show``: print an artifact's schema, provenance record and first rows."""
    path, frame, meta = _read_artifact(args.file)
    code_hash, code_source = _code_hash(meta, path)
    head = frame.head(args.rows)
    if args.json:
        doc = {
            "file": str(path),
            "rows": int(len(frame)),
            "columns": [{"name": str(c), "dtype": str(t)} for c, t in frame.dtypes.items()],
            "metadata": meta,
            "code_hash": code_hash,
            "code_hash_source": code_source,
            "head": json.loads(head.to_json(orient="records", date_format="iso", default_handler=str)),
        }
        print(json.dumps(doc, indent=2, allow_nan=False))
        return 0

    width = shutil.get_terminal_size((120, 24)).columns
    lines = [
        f"{path}",
        f"  artifact           {meta['artifact']} (schema version {meta['schema_version']})",
        f"  perchpipe version  {meta['perchpipe_version']}"
        + ("" if meta["perchpipe_version"] == __version__ else f" (installed: {__version__})"),
        f"  code hash          {code_hash or '-'}  [{code_source}]",
        f"  size               {len(frame)} rows x {frame.shape[1]} columns",
        "",
        "columns (units are in the names):",
    ]
    name_width = max((len(str(c)) for c in frame.columns), default=0)
    lines += [f"  {str(c):<{name_width}}  {t}" for c, t in frame.dtypes.items()]
    lines += ["", "config slice:"]
    config = meta["config"]
    lines.append(_indent(_yaml_dump(config)).rstrip("\n") if config else "  {} (empty)")
    lines += ["", "extra:"]
    extra = meta["extra"]
    if extra:
        short, cut = _abbreviate(extra)
        text = _indent(_yaml_dump(short)).rstrip("\n").splitlines()
        if len(text) > _MAX_EXTRA_LINES:
            text, cut = text[:_MAX_EXTRA_LINES] + ["  ..."], True
        lines += text
        if cut:
            lines.append(f"  (shortened; `{PROG} show --json {path}` prints everything)")
    else:
        lines.append("  {} (empty)")
    lines.append("")
    if args.rows:
        lines.append(f"first {len(head)} of {len(frame)} rows:")
        lines.append(head.to_string(line_width=width, max_colwidth=40) if len(head) else "  (no rows)")
    print("\n".join(lines))
    return 0


def add_parser(sub: Any) -> None:
    """Register ``show`` on the subcommand parsers ``sub``."""
    show = sub.add_parser(
        "show",
        help="schema, provenance and first rows of a Parquet artifact",
        description="Print a perchpipe Parquet artifact's columns and dtypes (units are in the names), "
        "its provenance record (artifact kind, perchpipe version, code hash, the config slice that "
        "produced it, extra records such as solver statuses) and its first rows.",
    )
    show.add_argument(
        "file", metavar="FILE.parquet", help="a perchpipe artifact, e.g. results/wing_study/table_1_1.parquet"
    )
    show.add_argument(
        "--rows",
        "-n",
        type=_argtype(_non_negative_int, "rows"),
        default=5,
        metavar="N",
        help="number of rows to print (default 5; 0 for none)",
    )
    show.add_argument(
        "--json", action="store_true", help="print everything (full metadata, first N rows) as one JSON document"
    )
    show.set_defaults(func=cmd_show)
