"""A study's report: the per-session CSV and one self-contained HTML page with its plots.

The plots are matplotlib figures written as inline SVG (no browser, no files
beside the page): the distribution of each key measure per condition, the
inputs per modality per condition, and each session's timeline of modalities.
"""

from __future__ import annotations

import csv
import html
import io
import textwrap
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from studio.formats.recording import RecordingError, read_recording
from studio.study.metrics import MODALITIES, GroupSummary, SessionMetrics, summarise

MODALITY_COLOURS = {
    "typed": "#1f5fbf",
    "spoken": "#7a4fbf",
    "pointing": "#d63c64",
    "guiding": "#2a9d4b",
    "buttons": "#e0a100",
}
DISTRIBUTIONS = (
    ("teach_time_s", "Time to teach (s)"),
    ("turns", "Turns"),
    ("confirm_questions", "Confirm questions"),
    ("error_count", "Errors"),
)
#: the timeline plot shows at most this many sessions (the table lists them all)
TIMELINE_ROWS = 60


def read_folder(
    folder: Path, progress: Callable[[Iterable[Path]], Iterable[Path]] | None = None
) -> tuple[list[SessionMetrics], list[str]]:
    """The metrics of every recording under ``folder``, and one problem line per unreadable file."""
    from studio.study.metrics import session_metrics

    paths = sorted(Path(folder).rglob("*.jsonl"))
    sessions, problems = [], []
    for path in progress(paths) if progress else paths:
        try:
            sessions.append(session_metrics(read_recording(path)))
        except RecordingError as exc:
            problems.append(f"{path.name}: skipped ({_one_line(exc, str(path))})")
        except (KeyError, TypeError, ValueError, AttributeError, IndexError) as exc:
            # the schema lets nothing through that summarising trips on; should it still,
            # the file is skipped as unreadable rather than losing the whole report
            problems.append(f"{path.name}: skipped (cannot summarise: {type(exc).__name__})")
    return sessions, problems


def _one_line(exc: Exception, path: str) -> str:
    return str(exc).removeprefix(f"{path}: ").replace("\n", " ")[:300]


#: the first characters that make a spreadsheet read a cell as a formula (OWASP)
FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")


def spreadsheet_cell(value: Any) -> Any:
    """A CSV cell a spreadsheet shows as text: a string starting like a formula gets a
    leading apostrophe (OWASP's CSV-injection advice); numbers stay numbers."""
    if isinstance(value, str) and value.startswith(FORMULA_STARTS):
        return "'" + value
    return value


def plot_text(value: Any) -> str:
    """A label as matplotlib draws it literally: ``$`` would start math markup
    (``a$^$b`` is a parse error that stopped the whole report)."""
    return str(value).replace("$", r"\$")


def write_csv(sessions: Sequence[SessionMetrics], path: Path) -> None:
    rows = [s.row() for s in sessions]
    columns: list[str] = []
    for row in rows:
        columns += [k for k in row if k not in columns]
    with Path(path).open("w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=columns, restval=0)
        writer.writeheader()
        writer.writerows({k: spreadsheet_cell(v) for k, v in row.items()} for row in rows)


def write_html(sessions: Sequence[SessionMetrics], path: Path, title: str) -> None:
    Path(path).write_text(report_html(sessions, title), encoding="utf-8")


def report_html(sessions: Sequence[SessionMetrics], title: str) -> str:
    by_condition = summarise(sessions, "condition")
    by_participant = summarise(sessions, "participant")
    parts = [
        f"<h1>{html.escape(title)}</h1>",
        f"<p>{len(sessions)} sessions, {len(by_participant)} participants, "
        f"{len(by_condition)} conditions. Definitions of every measure: docs/study.md.</p>",
        "<h2>Per condition</h2>",
        _summary_table(by_condition),
        _svg(distribution_figure(sessions)),
        _svg(modality_figure(by_condition)),
        "<h2>Per participant</h2>",
        _summary_table(by_participant),
        "<h2>Timelines</h2>",
        _svg(timeline_figure(sessions[:TIMELINE_ROWS])),
        "<h2>Per session</h2>",
        _session_table(sessions),
    ]
    return PAGE.format(title=html.escape(title), body="\n".join(parts))


PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<style>
body {{ font-family: system-ui, sans-serif; margin: 2em; color: #222; }}
table {{ border-collapse: collapse; margin: 1em 0; font-size: 13px; }}
th, td {{ border: 1px solid #ccc; padding: 3px 8px; text-align: right; }}
th {{ background: #f3f3f3; }} td.l, th.l {{ text-align: left; }}
svg {{ max-width: 100%; height: auto; display: block; margin: 1em 0; }}
</style></head><body>
{body}
</body></html>
"""


def _svg(fig: Figure) -> str:
    buf = io.StringIO()
    fig.savefig(buf, format="svg", bbox_inches="tight")
    text = buf.getvalue()
    return text[text.index("<svg") :]


def _groups(sessions: Sequence[SessionMetrics]) -> dict[str, list[SessionMetrics]]:
    out: dict[str, list[SessionMetrics]] = {}
    for s in sessions:
        out.setdefault(s.condition or "(none)", []).append(s)
    return dict(sorted(out.items()))


def distribution_figure(sessions: Sequence[SessionMetrics]) -> Figure:
    """One box plot per key measure, a box per condition, every session a dot."""
    groups = _groups(sessions)
    fig = Figure(figsize=(3.2 * len(DISTRIBUTIONS), 3.2))
    for i, (key, label) in enumerate(DISTRIBUTIONS):
        ax = fig.add_subplot(1, len(DISTRIBUTIONS), i + 1)
        data = [
            [_num(getattr(s, key)) for s in g if getattr(s, key) is not None]
            for g in groups.values()
        ]
        ax.boxplot(data, showfliers=False)
        for j, values in enumerate(data, start=1):
            xs = [j + 0.08 * ((k % 5) - 2) for k in range(len(values))]
            ax.scatter(xs, values, s=10, alpha=0.6, color="#d63c64", zorder=3)
        _name_ticks(ax, range(1, len(groups) + 1), [plot_text(g) for g in groups])
        ax.set_title(label, fontsize=10)
    fig.tight_layout()
    return fig


def modality_figure(by_condition: Sequence[GroupSummary]) -> Figure:
    """Mean inputs per modality per condition, stacked."""
    fig = Figure(figsize=(6.4, 3.2))
    ax = fig.add_subplot(1, 1, 1)
    names = [plot_text(g.name) for g in by_condition]
    bottom = [0.0] * len(names)
    for m in MODALITIES:
        values = [g.means[m] or 0.0 for g in by_condition]
        ax.bar(range(len(names)), values, bottom=bottom, label=m, color=MODALITY_COLOURS[m])
        bottom = [b + v for b, v in zip(bottom, values, strict=True)]
    _name_ticks(ax, range(len(names)), names)
    ax.set_ylabel("inputs per session (mean)")
    ax.set_title("Inputs per modality", fontsize=10)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    fig.tight_layout()
    return fig


#: characters per line of a group's name under its box or bar
TICK_WRAP = 12


def _name_ticks(ax: Any, positions: Iterable[float], names: Sequence[str]) -> None:
    """Group names under the x axis, wrapped onto short lines so that neighbours never overlap
    (rotated, long condition names ran into each other); many groups are slanted as well."""
    slant = len(names) > 3
    ax.set_xticks(
        list(positions),
        [textwrap.fill(n, TICK_WRAP) for n in names],
        fontsize=7,
        rotation=40 if slant else 0,
        ha="right" if slant else "center",
    )


def timeline_figure(sessions: Sequence[SessionMetrics]) -> Figure:
    """Each session a row: every input a tick at its time, coloured by modality."""
    rows = max(1, len(sessions))
    fig = Figure(figsize=(9.0, 1.0 + 0.25 * rows))
    ax = fig.add_subplot(1, 1, 1)
    for m in MODALITIES:
        xs = [t for s in sessions for (t, mod) in s.timeline if mod == m]
        ys = [i for i, s in enumerate(sessions) for (_, mod) in s.timeline if mod == m]
        ax.scatter(xs, ys, marker="|", s=80, color=MODALITY_COLOURS[m], label=m)
    for i, s in enumerate(sessions):
        spans = [(start, end - start) for start, end in s.executing]
        ax.broken_barh(spans, (i - 0.3, 0.6), color="#cccccc", zorder=0)
        if s.teach_time_s is not None and s.timeline:
            ax.scatter([s.timeline[0][0] + s.teach_time_s], [i], marker="*", s=40, color="black")
    ax.set_yticks(range(len(sessions)), [_session_label(s) for s in sessions], fontsize=7)
    ax.invert_yaxis()
    ax.set_xlabel("session time (s); ★ the dialogue reached Execute; grey: the robot executing")
    ax.set_title("Inputs over time, per session", fontsize=10)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    fig.tight_layout()
    return fig


def _session_label(s: SessionMetrics) -> str:
    return plot_text(f"{s.participant or '?'} · {s.condition or '?'} · {s.file[:15]}")


def _num(v: Any) -> float:
    return float(v)


def _summary_table(groups: Sequence[GroupSummary]) -> str:
    if not groups:
        return "<p>No sessions.</p>"
    keys = list(groups[0].means)
    head = "".join(f"<th>{html.escape(k)}</th>" for k in ("name", "sessions", "success", *keys))
    body = "".join(
        f"<tr><td class=l>{html.escape(g.name)}</td><td>{g.sessions}</td><td>{g.success_rate:.0%}</td>"
        + "".join(f"<td>{_cell(g.means[k])}</td>" for k in keys)
        + "</tr>"
        for g in groups
    )
    return f"<table><tr>{head}</tr>{body}</table>"


def _session_table(sessions: Sequence[SessionMetrics]) -> str:
    if not sessions:
        return "<p>No sessions.</p>"
    rows = [s.row() for s in sessions]
    keys = list(rows[0])
    for r in rows:
        keys += [k for k in r if k not in keys]
    head = "".join(f"<th>{html.escape(k)}</th>" for k in keys)
    body = "".join(
        "<tr>" + "".join(f"<td>{_cell(r.get(k, 0))}</td>" for k in keys) + "</tr>" for r in rows
    )
    return f"<table><tr>{head}</tr>{body}</table>"


def _cell(v: Any) -> str:
    if v is None:
        return "—"
    if isinstance(v, float):
        return f"{v:.3g}" if abs(v) < 1000 else f"{v:.0f}"
    return html.escape(str(v))
