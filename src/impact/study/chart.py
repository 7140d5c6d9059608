"""The paper's Fig. 9 as inline SVG: one stacked bar per method pair (no script, no file).

Each bar is split into the answers preferring the left method (provider costs), the right
method (its collision-free counterpart) and "cannot decide"; segment widths are shares of
the pair's answers, and each segment is labelled with its count. Under each bar: the count
of answers and the two-sided exact binomial test on the decided ones (`stats.py`). Only
presentation attributes (no `style`), so the page's Content-Security-Policy holds.
"""

from __future__ import annotations

from collections.abc import Sequence
from html import escape

from impact.study.stats import PairTally

WIDTH = 760
LABEL_W = 170  # each side's method label
BAR_X, BAR_W = LABEL_W + 10, WIDTH - 2 * (LABEL_W + 10)
ROW_H, BAR_H, TOP = 58, 24, 40
COLOURS = {"a": "#2b7bba", "b": "#e08a2c", "undecided": "#b4b4b4"}
FONT = 'font-family="sans-serif"'


def _text(x: float, y: float, text: str, anchor: str = "start", size: int = 13, **attrs) -> str:
    extra = "".join(f' {k.replace("_", "-")}="{escape(str(v))}"' for k, v in attrs.items())
    return (
        f'<text x="{x:.1f}" y="{y:.1f}" text-anchor="{anchor}" font-size="{size}" {FONT}{extra}>'
        f"{escape(text)}</text>"
    )


def _p_text(t: PairTally) -> str:
    p = t.p_value
    if p is None:
        return f"{t.answers} answer(s), none decided: no test"
    shown = f"{p:.3g}" if p >= 0.001 else "< 0.001"
    return f"{t.answers} answer(s); exact binomial test on the {t.decided} decided: p = {shown}"


def _legend() -> list[str]:
    parts, x = [], BAR_X
    legend = (
        ("a", "left method preferred"),
        ("b", "right method preferred"),
        ("undecided", "cannot decide"),
    )
    for key, label in legend:
        parts.append(f'<rect x="{x}" y="8" width="14" height="14" fill="{COLOURS[key]}"/>')
        parts.append(_text(x + 19, 20, label, size=12))
        x += 150
    return parts


def _bar(t: PairTally, y: float, costs_shown: bool) -> list[str]:
    parts = []
    left = t.method_a + (f" ({t.costs})" if costs_shown and t.costs else "")
    parts.append(_text(BAR_X - 8, y + BAR_H / 2 + 5, left, "end", font_weight="bold"))
    parts.append(_text(BAR_X + BAR_W + 8, y + BAR_H / 2 + 5, t.method_b, font_weight="bold"))
    total = t.answers
    x = float(BAR_X)
    for key, count in (("a", t.a_preferred), ("b", t.b_preferred), ("undecided", t.undecided)):
        if total == 0 or count == 0:
            continue
        w = BAR_W * count / total
        parts.append(
            f'<rect x="{x:.1f}" y="{y:.1f}" width="{w:.1f}" height="{BAR_H}" '
            f'fill="{COLOURS[key]}"><title>{escape(f"{key}: {count}")}</title></rect>'
        )
        if w >= 18:
            parts.append(_text(x + w / 2, y + BAR_H / 2 + 5, str(count), "middle", fill="#fff"))
        x += w
    if total == 0:
        parts.append(
            f'<rect x="{BAR_X}" y="{y:.1f}" width="{BAR_W}" height="{BAR_H}" fill="none" '
            'stroke="#999"/>'
        )
    parts.append(_text(BAR_X, y + BAR_H + 16, _p_text(t), size=11, fill="#444"))
    return parts


def preference_chart(tallies: Sequence[PairTally]) -> str:
    """The chart as an `<svg>` element; a one-line note when there is no answer yet."""
    if not tallies:
        return '<p class="empty">No answers yet.</p>'
    costs_shown = len({t.costs for t in tallies}) > 1
    height = TOP + ROW_H * len(tallies)
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{height}" '
        f'viewBox="0 0 {WIDTH} {height}" role="img" aria-label="preferences per method pair">',
        *_legend(),
    ]
    for i, t in enumerate(tallies):
        parts += _bar(t, TOP + ROW_H * i, costs_shown)
    parts.append("</svg>")
    return "\n".join(parts)
