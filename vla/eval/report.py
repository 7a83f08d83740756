"""Human-readable eval outputs: ``report.md``, a success-rate bar chart PNG and a rich terminal table.

All read the ``metrics.json`` dict that :func:`vla.eval.metrics.aggregate` (plus ``config``) builds.
Rates are shown in percent with their Wilson 95% intervals; steps are control steps.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from vla.data.atomic import atomic_file, atomic_write_text

CHART_FILE = "success_rate.png"
REPORT_FILE = "report.md"


def _pct(x: float | None) -> str:
    return "-" if x is None else f"{100 * x:.1f}%"


def _ci(ci: list[float]) -> str:
    return f"[{100 * ci[0]:.1f}, {100 * ci[1]:.1f}]"


def _ms(x: float | None) -> str:
    return "-" if x is None else f"{x:.2f}"


def _modes(modes: Mapping[str, int]) -> str:
    seen = [f"{k} {v}" for k, v in sorted(modes.items(), key=lambda kv: (-kv[1], kv[0])) if v]
    return ", ".join(seen) or "-"


def title(metrics: Mapping[str, Any]) -> str:
    """One line naming what was evaluated (checkpoint, condition, executor)."""
    c = metrics.get("config", {})
    parts = [str(c.get("checkpoint", "?"))]
    cond = c.get("condition", {})
    if isinstance(cond, Mapping) and cond.get("name"):
        parts.append(f"condition {cond['name']}")
    ex = c.get("executor", {})
    if isinstance(ex, Mapping) and ex.get("name"):
        r = ex.get("replan_interval")
        extra = (f"r={r}" if r else "r=k, open loop") if ex["name"] == "receding" else f"m={ex.get('m')}"
        parts.append(f"executor {ex['name']} ({extra})")
    if c.get("quantize") not in (None, "none"):
        parts.append(f"quantize {c['quantize']}")
    if c.get("instruction"):
        parts.append(f'instruction "{c["instruction"]}"')
    return ", ".join(parts)


def task_rows(metrics: Mapping[str, Any]) -> list[list[str]]:
    """Table rows: task, success rate, 95% CI, successes/episodes, mean steps, failure modes; then overall."""
    rows = []
    for name, t in metrics["tasks"].items():
        rows.append(
            [
                name,
                _pct(t["success_rate"]),
                _ci(t["ci95"]),
                f"{t['successes']}/{t['episodes']}",
                f"{t['mean_steps']:.0f}",
                _modes(t["failure_modes"]),
            ]
        )
    o = metrics["overall"]
    rows.append(
        [
            "overall",
            _pct(o["success_rate"]),
            _ci(o.get("ci95", [0.0, 1.0])),
            f"{o['successes']}/{o['episodes']}",
            "",
            _modes(o.get("failure_modes", {})),
        ]
    )
    return rows


HEADER = ["task", "success", "95% CI", "n", "mean steps", "failure modes"]


def write_chart(metrics: Mapping[str, Any], path: Path | str) -> Path:
    """A bar chart of the per-task success rates (%) with Wilson 95% error bars, as a PNG (matplotlib Agg)."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    names = list(metrics["tasks"])
    rates = [100 * metrics["tasks"][n]["success_rate"] for n in names]
    lo = [r - 100 * metrics["tasks"][n]["ci95"][0] for r, n in zip(rates, names)]
    hi = [100 * metrics["tasks"][n]["ci95"][1] - r for r, n in zip(rates, names)]
    fig, ax = plt.subplots(figsize=(max(4.0, 1.3 * len(names) + 1.5), 3.6), dpi=100)
    try:
        bars = ax.bar(names, rates, yerr=[lo, hi], capsize=4, color="#4c72b0", ecolor="#333333")
        for b, r in zip(bars, rates):
            inside = r >= 12
            y, color = (2, "white") if inside else (r + 1, "#222222")
            ax.text(
                b.get_x() + b.get_width() / 2,
                y,
                f"{r:.0f}%",
                ha="center",
                va="bottom",
                color=color,
                fontsize=9,
            )
        ax.set_ylim(0, 105)
        ax.set_ylabel("success rate (%)")
        o = metrics["overall"]
        ax.set_title(f"success per task (overall {_pct(o['success_rate'])}, n={o['episodes']})", fontsize=10)
        ax.tick_params(axis="x", labelrotation=20, labelsize=8)
        fig.tight_layout()
        path = Path(path)
        with atomic_file(path) as tmp:
            fig.savefig(tmp, format="png")
    finally:
        plt.close(fig)
    return path


def markdown(
    metrics: Mapping[str, Any], chart: str | None = CHART_FILE, videos: list[str] | None = None
) -> str:
    """The text of report.md: what was run, the task table, policy timings, the chart and the videos."""
    p = metrics.get("policy", {})
    c = metrics.get("config", {})
    lines = [f"# Eval: {title(metrics)}", ""]
    seed, n = c.get("seed"), metrics["overall"]["episodes"]
    last = "?" if seed is None else seed + c.get("episodes", n) - 1
    task = c.get("task", {}).get("name") if isinstance(c.get("task"), Mapping) else c.get("task")
    lines.append(f"task `{task}`, {n} episodes, seeds {seed}..{last}")
    if metrics.get("shards"):
        lines.append(
            f"merged from {len(metrics['shards'])} shards: " + ", ".join(f"`{s}`" for s in metrics["shards"])
        )
    lines += ["", "| " + " | ".join(HEADER) + " |", "|" + "---|" * len(HEADER)]
    for row in task_rows(metrics):
        lines.append("| " + " | ".join(row) + " |")
    lines += [
        "",
        "## Policy",
        "",
        f"- parameters: {p.get('params') if p.get('params') is not None else '-'}",
        f"- inference per call: p50 {_ms(p.get('inference_ms_p50'))} ms, "
        f"p95 {_ms(p.get('inference_ms_p95'))} ms",
        f"- policy calls per episode: {p.get('calls_per_episode', 0):.1f}",
        f"- wrong-object rate: {_pct(metrics['overall'].get('wrong_object_rate'))}",
    ]
    if chart:
        lines += ["", f"![success rate per task]({chart})"]
    if videos:
        lines += ["", "## Videos", ""] + [f"- [{v}]({v})" for v in videos]
    return "\n".join(lines) + "\n"


def write_report(run_dir: Path | str, metrics: Mapping[str, Any], videos: list[str] | None = None) -> Path:
    """Write ``report.md`` and ``success_rate.png`` into ``run_dir``; returns the report's path."""
    run_dir = Path(run_dir)
    write_chart(metrics, run_dir / CHART_FILE)
    return atomic_write_text(run_dir / REPORT_FILE, markdown(metrics, CHART_FILE, videos))


def summary_table(metrics: Mapping[str, Any]):
    """A ``rich.table.Table`` of the per-task results and policy timings."""
    from rich.table import Table

    p = metrics.get("policy", {})
    caption = (
        f"inference p50 {_ms(p.get('inference_ms_p50'))} ms, p95 {_ms(p.get('inference_ms_p95'))} ms; "
        f"{p.get('calls_per_episode', 0):.1f} calls/episode"
    )
    table = Table(title=f"eval: {title(metrics)}", caption=caption)
    for h in HEADER:
        table.add_column(h, justify="left" if h in ("task", "failure modes") else "right")
    rows = task_rows(metrics)
    for i, row in enumerate(rows):
        table.add_row(*row, style="bold" if i == len(rows) - 1 else None, end_section=i == len(rows) - 2)
    return table


def print_summary(metrics: Mapping[str, Any], console=None) -> None:
    """Print :func:`summary_table` to ``console`` (a rich Console; default stdout)."""
    from rich.console import Console

    (console or Console()).print(summary_table(metrics))
