"""Markdown building blocks of the reports: tables and number formatting (standard library only)."""

from __future__ import annotations

import math

__all__ = ["table", "fmt", "fmt_seconds", "code", "link", "escape"]


def escape(text) -> str:
    """``text`` safe inside a table cell (pipes escaped, newlines removed)."""
    return str(text).replace("|", "\\|").replace("\n", " ")


def fmt(x, digits=6) -> str:
    """A number for a report cell: ``None``/NaN as an em dash, ints as is, floats to ``digits`` significant digits."""
    if x is None:
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    if isinstance(x, float):
        if not math.isfinite(x):
            return "—" if math.isnan(x) else ("∞" if x > 0 else "−∞")
        if x == 0:
            return "0"
        if 1e-3 <= abs(x) < 1e5:
            return f"{x:.{digits}g}"
        return f"{x:.{max(digits - 1, 1)}e}"
    return str(x)


def fmt_seconds(s) -> str:
    """A run time: ``0.12 s``, ``3.4 ms``, ``—`` when unknown."""
    if s is None or (isinstance(s, float) and not math.isfinite(s)):
        return "—"
    s = float(s)
    if s >= 1:
        return f"{s:.2f} s"
    if s >= 1e-3:
        return f"{s * 1e3:.3g} ms"
    return f"{s * 1e6:.3g} µs"


def code(text) -> str:
    """Inline code (backticks doubled when the text has one)."""
    t = str(text)
    return f"`` {t} ``" if "`" in t else f"`{t}`"


def link(text, target) -> str:
    return f"[{escape(text)}]({target})"


def table(headers, rows, align=None) -> list:
    """A Markdown table as a list of lines.

    Parameters
    ----------
    headers : sequence of str
    rows : iterable of sequences
        Cells: strings are used as given (escaped), numbers through :func:`fmt`.
    align : str, optional
        One letter per column: ``l``, ``r`` or ``c`` (default: numbers right, text left).

    Examples
    --------
    >>> print("\\n".join(table(["a", "b"], [["x", 1.5]])))
    | a | b |
    | --- | ---: |
    | x | 1.5 |
    """
    rows = [list(r) for r in rows]
    n = len(headers)
    for r in rows:
        if len(r) != n:
            raise ValueError(f"row {r!r} has {len(r)} cells, the table {n}")
    if align is None:
        align = "".join("r" if rows and all(isinstance(r[j], (int, float)) and not isinstance(r[j], bool) or r[j] is None
                                            for r in rows) else "l" for j in range(n))
    rule = {"l": "---", "r": "---:", "c": ":---:"}
    out = ["| " + " | ".join(escape(h) for h in headers) + " |", "| " + " | ".join(rule[a] for a in align) + " |"]
    for r in rows:
        out.append("| " + " | ".join(escape(c) if isinstance(c, str) else fmt(c) for c in r) + " |")
    return out
