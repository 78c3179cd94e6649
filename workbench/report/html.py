"""Assemble report sections into one self-contained HTML page (figures as PNG beside it)."""

from __future__ import annotations

import datetime
import json
from pathlib import Path
from typing import Sequence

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
{% if any_synthetic %}<p class="synthetic"><b>Synthetic data.</b> Sections marked SYNTHETIC are
computed from generated data sets (labelled <code>synthetic = true</code> in their
dataset.toml), not from measurements.</p>{% endif %}
<nav><ol>{% for s in sections %}<li><a href="#s{{ loop.index }}">{{ s.title }}</a></li>{% endfor %}</ol></nav>
{% for s in sections %}
<section id="s{{ loop.index }}"><h2>{{ s.title }}{% if s.synthetic %} <span class="synthetic">SYNTHETIC DATA</span>{% endif %}</h2>
{{ s.body_html }}
{% for f in s.figures %}<figure><img src="{{ f.path }}" alt="{{ f.caption }}"><figcaption>{{ f.caption }}</figcaption></figure>{% endfor %}
{% if s.provenance %}<details><summary>provenance</summary><pre>{{ s.provenance_json }}</pre></details>{% endif %}
</section>
{% endfor %}
</body></html>
"""


def write_report(sections: Sequence[Section], outdir: str | Path, title: str) -> Path:
    """Write ``outdir/index.html`` from ``sections``; returns its path."""
    import jinja2

    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    env = jinja2.Environment(autoescape=False)
    page = env.from_string(_TEMPLATE).render(
        title=title, version=__version__, date=datetime.date.today().isoformat(),
        any_synthetic=any(s.synthetic for s in sections),
        sections=[dict(title=s.title, body_html=s.body_html, figures=s.figures, synthetic=s.synthetic,
                       provenance=s.provenance,
                       provenance_json=json.dumps(s.provenance, indent=1, default=str)
                       .replace("&", "&amp;").replace("<", "&lt;"))
                  for s in sections])
    return write_atomic(outdir / "index.html", page)
