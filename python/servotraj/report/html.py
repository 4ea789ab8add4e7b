"""The page's building blocks: escaping, the style sheet, tables, images as data URIs, status cells."""
from __future__ import annotations

import base64
import html
import re
from pathlib import Path
from typing import Any, Iterable, Optional, Sequence

from .collect import Plan, ReportData

__all__ = ["esc", "CSS", "data_uri", "table", "Raw", "NUMERIC", "status_cell", "missing_notice", "same_mark"]


def esc(text: Any) -> str:
    """``text`` escaped for HTML (quotes too)."""
    return html.escape(str(text), quote=True)


CSS = """
body{font-family:system-ui,-apple-system,'Segoe UI',Roboto,sans-serif;margin:0;color:#1d2330;background:#f6f7f9;line-height:1.45}
header{background:#1d2b45;color:#fff;padding:22px 36px}
header h1{margin:0 0 4px;font-size:26px} header p{margin:2px 0;color:#c9d3e6;font-size:14px}
nav{background:#fff;border-bottom:1px solid #dde1e7;padding:8px 36px;position:sticky;top:0;z-index:2;font-size:14px}
nav a{margin-right:18px;color:#1d5fbf;text-decoration:none} nav a:hover{text-decoration:underline}
main{max-width:1180px;margin:0 auto;padding:10px 36px 60px}
h2{border-bottom:2px solid #1d2b45;padding-bottom:4px;margin-top:38px} h3{margin-top:26px}
table{border-collapse:collapse;margin:10px 0 6px;background:#fff;font-size:14px;min-width:60%;max-width:100%}
th,td{border:1px solid #d5dae2;padding:5px 9px;text-align:left;vertical-align:top}
th{background:#eef1f5} td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
tr.sub td{background:#fafbfc;color:#555}
.cite{font-size:12.5px;color:#5a6372;margin:2px 0 14px}
.cards{display:flex;flex-wrap:wrap;gap:14px;margin-top:14px}
.card{background:#fff;border:1px solid #d5dae2;border-radius:8px;padding:12px 16px;flex:1 1 300px}
.card h3{margin:0 0 6px;font-size:16px} .card .big{font-size:22px;font-weight:600}
.ok{color:#17803d;font-weight:600} .bad{color:#b3261e;font-weight:600} .na{color:#8a6d00;font-weight:600}
.notice{background:#fff7d6;border:1px solid #e9cf6b;border-radius:6px;padding:10px 14px;margin:12px 0}
figure{background:#fff;border:1px solid #d5dae2;border-radius:8px;margin:18px 0;padding:12px}
figure img{max-width:100%;height:auto;display:block;margin:0 auto}
figcaption{font-size:14px;margin-top:8px} figcaption b{color:#1d2b45}
.file{font-family:ui-monospace,Menlo,monospace;font-size:12px;color:#5a6372}
details{margin:8px 0} summary{cursor:pointer;color:#1d5fbf}
pre{background:#fff;border:1px solid #d5dae2;padding:10px;overflow:auto;font-size:12px;max-height:420px}
code{font-family:ui-monospace,Menlo,monospace;font-size:13px}
"""  # noqa: E501 (one rule a line)


def data_uri(path: Path) -> str:
    """The image at ``path`` as a base64 data URI, so the page stands alone."""
    kind = {".png": "image/png", ".gif": "image/gif", ".jpg": "image/jpeg", ".svg": "image/svg+xml"}.get(
        path.suffix.lower(), "application/octet-stream")
    return f"data:{kind};base64,{base64.b64encode(path.read_bytes()).decode('ascii')}"


def table(head: Sequence[str], rows: Iterable[Sequence[Any]], numeric_from: int = 1) -> str:
    """An HTML table; cells from column ``numeric_from`` on that look like numbers are right-aligned."""
    out = ["<table><thead><tr>" + "".join(f"<th>{esc(h)}</th>" for h in head) + "</tr></thead><tbody>"]
    for row in rows:
        cls = ""
        if row and isinstance(row[0], tuple):  # ("sub", first cell)
            cls, row = ' class="sub"', [row[0][1], *row[1:]]
        cells = []
        for i, c in enumerate(row):
            raw = isinstance(c, Raw)
            text = str(c) if raw else esc(c)
            numeric = i >= numeric_from and not raw and NUMERIC.match(str(c))
            cells.append(f"<td class=\"num\">{text}</td>" if numeric else f"<td>{text}</td>")
        out.append(f"<tr{cls}>" + "".join(cells) + "</tr>")
    out.append("</tbody></table>")
    return "\n".join(out)


class Raw(str):
    """HTML that is already safe."""


NUMERIC = re.compile(r"^[-+(]?[0-9.]")


def status_cell(plan: Optional[Plan]) -> Raw:
    """A plan's verification as a coloured cell: verified, violated, or not checked."""
    if plan is None:
        return Raw('<span class="na">no plan</span>')
    if plan.verified is True:
        return Raw(f'<span class="ok">verified ({len(plan.checks)} checks)</span>')
    if plan.verified is False:
        return Raw(f'<span class="bad">VIOLATES ITS LIMITS ({len(plan.checks) - sum(c.ok for c in plan.checks)}'
                    f' of {len(plan.checks)} checks fail)</span>')
    return Raw(f'<span class="na" title="{esc(plan.verify_error)}">not verified</span>')


def missing_notice(data: ReportData, planner: str, what: str, cmd: str = "") -> str:
    """The notice that stands where a planner's plan folder is missing, with the command that writes it."""
    cmd = cmd or {"belt": "servotraj belt --out DIR/belt", "coop": "servotraj coop --out DIR/coop",
                  "mintime": "servotraj mintime --locus s --robots 2 --out DIR/mintime/s2"}[planner]
    return (f'<div class="notice">No {esc(what)} plan was found in <code>{esc(data.source)}</code>, so this part '
            f'is empty. Run <code>servotraj demo --out {esc(data.source)}</code> (or <code>{esc(cmd)}</code>) and '
            f'then <code>servotraj report</code> again.</div>')


def same_mark(a: Optional[float], b: Optional[float]) -> str:
    """How servotraj's figure ``b`` compares with the thesis's ``a``: same, or their ratio."""
    if a is None or b is None:
        return "-"
    return "same" if abs(a - b) <= 1e-9 * max(abs(a), abs(b), 1e-300) else f"differs ({b / a:.4g}x)" if a else "differs"
