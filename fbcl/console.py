"""Output for the person at the terminal: a line, and plain aligned tables (library code logs instead).

The console script, the commands and the pipeline runner print through these.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Iterable, Sequence
from typing import Any


def format_table(rows: Iterable[Sequence[Any]], headers: Sequence[str]) -> str:
    """A plain aligned text table; floats get 4 significant decimals."""

    def cell(v: Any) -> str:
        if v is None:
            return "-"
        if isinstance(v, float):
            return (
                "nan" if math.isnan(v) else f"{v:.4g}" if abs(v) >= 1e4 else f"{v:.4f}".rstrip("0").rstrip(".") or "0"
            )
        return str(v)

    body = [[cell(v) for v in row] for row in rows]
    widths = [max([len(h)] + [len(r[i]) for r in body]) for i, h in enumerate(headers)]
    line = "  ".join(h.rjust(w) for h, w in zip(headers, widths))
    out = [line, "  ".join("-" * w for w in widths)]
    out += ["  ".join(c.rjust(w) for c, w in zip(r, widths)) for r in body]
    return "\n".join(out)


def show(text: str) -> None:
    """Command output for the person at the terminal (library code logs instead)."""
    sys.stdout.write(text + "\n")
    sys.stdout.flush()
