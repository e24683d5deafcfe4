"""The reproduction report: ``report.md`` beside its figures, ``report.html`` on its own.

Both are made from the same :class:`~auvfleet.reproduce.sections.Section` list: per
experiment the question it asks in plain words, how it was run, its tables with the
paper's numbers beside ours, its figures and what it found. The HTML file embeds every
figure as a base64 PNG, so it can be mailed or archived as one file.
"""

from __future__ import annotations

import base64
import html
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from auvfleet.io.atomic import write_text_atomic

from .sections import Section, Table

__all__ = ["ReportInfo", "write_reports"]

INTRO = (
    "This report reruns the experiments of Sun & Lv (2025), *Multi-AUV Dynamic Cooperative "
    "Path Planning with Hybrid Particle Swarm and Dynamic Window Algorithm in "
    "Three-Dimensional Terrain and Ocean Current Environment* (Biomimetics 10:536), with "
    "auvfleet. The paper plans paths for a fleet of autonomous underwater vehicles over a "
    "seabed with seamounts, solid obstacles and moving obstacles, in a layered ocean "
    "current, with an improved particle swarm optimiser (IMOPSO), then flies them with an "
    "improved dynamic window approach (DWA) that dodges what the global plan could not "
    "foresee. A plan is scored by a weighted total fitness: path length, energy spent "
    "against the current, smoothness (turning), threat penalty (nearness to obstacles), "
    "plus penalties for unsafe separation or lost communication between vehicles. Lower "
    "is better for every one of them.\n\n"
    "The paper reports one run per experiment on a map it does not publish. Here every "
    "experiment runs over many seeds on auvfleet's built-in scene (the paper's description "
    "turned into a data file), and reports mean ± standard deviation, paired significance "
    "tests, and the paper's own numbers beside ours where it gives any. Absolute values "
    "differ with the scene; orderings and relative differences are what carry over."
)


@dataclass
class ReportInfo:
    markdown: Path
    html: Path


def _md_table(t: Table) -> list[str]:
    def esc(c: str) -> str:
        return str(c).replace("|", "\\|")

    lines = [f"**{t.title}** (`{t.name}.csv`)", ""]
    lines.append("| " + " | ".join(esc(c) for c in t.shown_columns) + " |")
    lines.append(
        "|" + "|".join("---" if i == 0 else "---:" for i in range(len(t.shown_columns))) + "|"
    )
    lines += ["| " + " | ".join(esc(c) for c in row) + " |" for row in t.shown_rows]
    if t.note:
        lines += ["", f"*{t.note}*"]
    return [*lines, ""]


def markdown_report(sections: Sequence[Section], header: Sequence[str]) -> str:
    lines = ["# Reproduction of Sun & Lv (2025) with auvfleet", "", INTRO, ""]
    lines += [f"- {h}" for h in header] + [""]
    lines += ["## Summary", ""]
    lines += [f"- **{s.title}.** {s.findings[i]}" for s in sections for i in s.headline] + [""]
    lines += ["## Contents", ""] + [f"- {s.title}" for s in sections] + [""]
    for s in sections:
        lines += [f"## {s.title}", "", f"**What it asks.** {s.question}", ""]
        lines += [f"**How it was run.** {s.method}", ""]
        for t in s.tables:
            lines += _md_table(t)
        lines += ["**What it found.**", ""] + [f"- {f}" for f in s.findings] + [""]
        for p in s.problems:
            lines += [f"> **Problem:** {p}", ""]
        for f in s.figures:
            lines += [f"![{f.caption}]({f.file})", "", f"*{f.caption}*", ""]
        data = ", ".join(f"`{d.name}.csv`" for d in s.data_tables)
        if data:
            lines += [f"Per-run data: {data}.", ""]
    return "\n".join(lines)


_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;max-width:1100px;
margin:2em auto;padding:0 1em;line-height:1.45;color:#222}
table{border-collapse:collapse;margin:.6em 0;font-size:.88em}
th,td{border:1px solid #ccc;padding:.25em .5em}td{text-align:right}
td:first-child,th:first-child{text-align:left}th{background:#f1f3f6}
figure{margin:1em 0}figure img{max-width:100%;border:1px solid #ddd}
figcaption{font-size:.88em;color:#555}.note{font-size:.85em;color:#555}
.problem{background:#fde8e8;padding:.5em;border-left:4px solid #c00}
"""


def html_report(sections: Sequence[Section], header: Sequence[str], folder: Path) -> str:
    e = html.escape
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        "<title>Reproduction of Sun &amp; Lv (2025) with auvfleet</title>",
        f"<style>{_CSS}</style></head><body>",
        "<h1>Reproduction of Sun &amp; Lv (2025) with auvfleet</h1>",
    ]
    for para in INTRO.split("\n\n"):
        text = e(para)
        text = text.replace("*Multi-AUV", "<em>Multi-AUV").replace(
            "Environment*", "Environment</em>"
        )
        parts.append(f"<p>{text}</p>")
    parts.append("<ul>" + "".join(f"<li>{e(h)}</li>" for h in header) + "</ul>")
    parts.append("<h2>Summary</h2><ul>")
    parts += [
        f"<li><b>{e(s.title)}.</b> {e(s.findings[i])}</li>" for s in sections for i in s.headline
    ]
    parts.append("</ul>")
    parts.append("<h2>Contents</h2><ul>")
    parts += [f"<li><a href='#{s.experiment}'>{e(s.title)}</a></li>" for s in sections]
    parts.append("</ul>")
    for s in sections:
        parts.append(f"<h2 id='{s.experiment}'>{e(s.title)}</h2>")
        parts.append(f"<p><b>What it asks.</b> {e(s.question)}</p>")
        parts.append(f"<p><b>How it was run.</b> {e(s.method.replace('`', ''))}</p>")
        for t in s.tables:
            parts.append(f"<p><b>{e(t.title)}</b> (<code>{e(t.name)}.csv</code>)</p><table><tr>")
            parts += [f"<th>{e(c)}</th>" for c in t.shown_columns]
            parts.append("</tr>")
            for row in t.shown_rows:
                parts.append("<tr>" + "".join(f"<td>{e(str(c))}</td>" for c in row) + "</tr>")
            parts.append("</table>")
            if t.note:
                parts.append(f"<p class='note'>{e(t.note)}</p>")
        parts.append("<p><b>What it found.</b></p><ul>")
        parts += [f"<li>{e(f)}</li>" for f in s.findings]
        parts.append("</ul>")
        parts += [f"<p class='problem'>Problem: {e(p)}</p>" for p in s.problems]
        for f in s.figures:
            data = base64.b64encode((folder / f.file).read_bytes()).decode("ascii")
            parts.append(
                f"<figure><img alt='{e(f.caption)}' src='data:image/png;base64,{data}'>"
                f"<figcaption>{e(f.caption)}</figcaption></figure>"
            )
        if s.data_tables:
            names = ", ".join(f"<code>{e(d.name)}.csv</code>" for d in s.data_tables)
            parts.append(f"<p class='note'>Per-run data: {names}.</p>")
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def write_reports(sections: Sequence[Section], header: Sequence[str], folder: Path) -> ReportInfo:
    """Write ``report.md`` and ``report.html`` into ``folder`` (atomically)."""
    md = folder / "report.md"
    page = folder / "report.html"
    write_text_atomic(md, markdown_report(sections, header) + "\n")
    write_text_atomic(page, html_report(sections, header, folder))
    return ReportInfo(md, page)
