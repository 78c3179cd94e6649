"""HTML report: sections rendered from result records; nothing is computed here.

Each stage has a module here with a function building a :class:`Section` from its records
(tables as HTML fragments, matplotlib figures saved as PNG into the report folder);
:func:`workbench.report.html.write_report` assembles the page. A section built from synthetic
data says so in its heading.
"""

from __future__ import annotations

import dataclasses
import html as _html
from typing import Any, Sequence


@dataclasses.dataclass(frozen=True)
class Figure:
    path: str       # relative to the report folder
    caption: str


@dataclasses.dataclass(frozen=True)
class Section:
    title: str
    body_html: str                       # paragraphs and tables (use html_table)
    figures: tuple[Figure, ...] = ()
    synthetic: bool = False              # any input synthetic -> labelled in the heading
    provenance: dict[str, Any] = dataclasses.field(default_factory=dict)


def html_table(rows: Sequence[Sequence[Any]], header: Sequence[str], caption: str = "") -> str:
    """A plain HTML table; floats to 4 significant digits, everything escaped."""
    def cell(v):
        if isinstance(v, float):
            return f"{v:.4g}"
        return _html.escape(str(v))

    head = "".join(f"<th>{_html.escape(str(h))}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{cell(v)}</td>" for v in r) + "</tr>" for r in rows)
    cap = f"<caption>{_html.escape(caption)}</caption>" if caption else ""
    return f"<table>{cap}<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def escape(text: str) -> str:
    return _html.escape(text)
