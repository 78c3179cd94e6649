"""Assemble report sections into one self-contained HTML page (figures as PNG beside it)."""

from __future__ import annotations

import datetime
import html as _html
import json
from pathlib import Path
from typing import Sequence

import jinja2

from .. import __version__
from ..records import write_atomic
from . import Section

_TEMPLATE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>{{ title }}</title>
<style>
body { font-family: sans-serif; max-width: 980px; margin: 2em auto; color: #222; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 3px 8px; text-align: right; }
th { background: #eee; } caption { font-weight: bold; margin-bottom: 0.3em; text-align: left; }
.synthetic { background: #fff3cd; border: 1px solid #e0b000; padding: 0.4em; }
.warn { color: #a00; } figure { margin: 1em 0; } img { max-width: 100%; }
details { font-size: 0.8em; color: #555; }
</style></head><body>
<h1>{{ title }}</h1>
<p>workbench {{ version }}, generated {{ date }}. Every figure and table below is rendered from a
result record; the JSON of each section's provenance is under its heading.</p>
<p>FE engine: every FE result here names its engine in its provenance (<code>engine</code>).
The default is the workbench's compiled kernel (numba), which assembles the tangent 12-25 x
faster than SfePy's generic terms (0.008 s against 0.097 s per Newton iteration on the 8 k-DOF
TC90D coupon, forces equal to 6e-14); SfePy is the reference engine it is checked against, and
<code>--engine sfepy</code> on <code>coupon simulate</code>, <code>tire inflate</code> and
<code>tire deflect</code> re-solves any static result through SfePy's own terms.</p>
{% if any_synthetic %}<p class="synthetic"><b>Synthetic data.</b> Sections marked SYNTHETIC are
computed from generated data sets (labelled <code>synthetic = true</code> in their
dataset.toml), not from measurements.</p>{% endif %}
{% if summary %}<section id="summary"><h2>Predictions and fits against the tests</h2>
<table><thead><tr><th>stage</th><th>quantity</th><th>unit</th><th>model</th><th>test</th><th>difference</th><th>basis</th></tr></thead><tbody>
{% for r in summary %}<tr><td>{{ r.stage }}</td><td>{{ r.quantity }}</td><td>{{ r.unit }}</td><td>{{ r.model }}</td><td>{{ r.test }}</td><td>{{ r.difference }}</td><td>{{ r.basis }}</td></tr>
{% endfor %}</tbody></table>{% if summary_synthetic %}<p class="synthetic">Rows of stages marked SYNTHETIC
below compare with generated data, not with measurements.</p>{% endif %}</section>{% endif %}
<nav><ol>{% for s in sections %}<li><a href="#s{{ loop.index }}">{{ s.title }}</a></li>{% endfor %}</ol></nav>
{% for s in sections %}
<section id="s{{ loop.index }}"><h2>{{ s.title }}{% if s.synthetic %} <span class="synthetic">SYNTHETIC DATA</span>{% endif %}</h2>
{{ s.body_html }}
{% for f in s.figures %}<figure><img src="{{ f.path }}" alt="{{ f.caption }}"><figcaption>{{ f.caption }}</figcaption></figure>{% endfor %}
{% if s.inputs %}<details><summary>inputs and their SHA-256 (cache key {{ s.key }})</summary>
<table><thead><tr><th>input</th><th>SHA-256</th></tr></thead><tbody>{% for name, digest in s.inputs %}<tr><td>{{ name }}</td><td><code>{{ digest }}</code></td></tr>{% endfor %}</tbody></table></details>{% endif %}
{% if s.provenance %}<details><summary>provenance</summary><pre>{{ s.provenance_json }}</pre></details>{% endif %}
</section>
{% endfor %}
</body></html>
"""


#: SI units of summary rows -> the unit the page shows them in, and the factor
_DISPLAY_UNITS = {"N/m": ("N/mm", 1e-3), "Pa": ("MPa", 1e-6)}


def _number(v, factor: float = 1.0) -> str:
    return "" if v is None else f"{v * factor:.4g}" if isinstance(v, (int, float)) else str(v)


def _summary_row(r: dict) -> dict:
    """A predictions-vs-tests row (SI) as the page's cells, in the lab's display units."""
    unit, factor = _DISPLAY_UNITS.get(r.get("unit", ""), (r.get("unit", ""), 1.0))
    diff = r.get("difference_percent")
    return {k: _html.escape(str(v)) for k, v in {
        "stage": r.get("stage", ""), "quantity": r.get("quantity", ""), "unit": unit,
        "model": _number(r.get("model"), factor), "test": _number(r.get("test"), factor),
        "difference": "" if diff is None else f"{diff:+.1f} %", "basis": r.get("basis", "")}.items()}


def _input_rows(doc: dict) -> list[tuple[str, str]]:
    """(input, SHA-256) of a stage's inputs document (pipeline.stage_inputs)."""
    rows = []
    for name, d in (doc.get("datasets") or {}).items():
        if d is None:
            rows.append((f"dataset {name}", "absent"))
            continue
        rows.append((f"dataset {d['id']}{' (SYNTHETIC)' if d['synthetic'] else ''}", d["digest"]))
        rows += [(f"  {d['id']}/{p}", h) for p, h in d["files"].items()]
    rows += [(f"model folder fe_models/{m}", h or "absent") for m, h in (doc.get("models") or {}).items()]
    rows += [(f"result of stage {u}", k or "not run") for u, k in (doc.get("upstream") or {}).items()]
    if doc.get("workbench"):
        rows.append(("workbench version + source digest", doc["workbench"]))
    return rows


def write_report(sections: Sequence[Section], outdir: str | Path, title: str,
                 summary: Sequence[dict] | None = None, inputs: Sequence[dict | None] | None = None) -> Path:
    """Write ``outdir/index.html`` from ``sections``; returns its path.

    ``summary``: rows of the predictions-vs-tests table at the top (keys stage, quantity, unit
    (SI), model, test, difference_percent, basis; :func:`workbench.pipeline.prediction_rows`);
    ``inputs``: per section, the document of its inputs and their hashes (or None).
    """
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    env = jinja2.Environment(autoescape=False)
    page = env.from_string(_TEMPLATE).render(
        title=title, version=__version__, date=datetime.date.today().isoformat(),
        any_synthetic=any(s.synthetic for s in sections),
        summary=[_summary_row(r) for r in summary or ()],
        summary_synthetic=any(s.synthetic for s in sections),
        sections=[dict(title=s.title, body_html=s.body_html, figures=s.figures, synthetic=s.synthetic,
                       provenance=s.provenance,
                       provenance_json=json.dumps(s.provenance, indent=1, default=str)
                       .replace("&", "&amp;").replace("<", "&lt;"),
                       inputs=[(_html.escape(n), _html.escape(h)) for n, h in _input_rows(doc or {})],
                       key=_html.escape(str((doc or {}).get("key") or "none: not cached")))
                  for s, doc in zip(sections, inputs or [None] * len(sections))])
    return write_atomic(outdir / "index.html", page)
