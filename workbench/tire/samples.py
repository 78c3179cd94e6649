"""Profile sample points of a cut half section: the record, its CSV file, and a polyline cut
into pieces of sample points.

Coordinates of a cross-section (section 4.2, figure 4.4): ``r`` is the radial distance from the
axle (the study's x, in the centre plane), ``z`` the axial distance from the centre plane (the
study's y). Only the half section z >= 0 is described; the other half is its mirror image.
Sample points come in pieces, each chain (outer, inner) ordered from the centre plane to the
bead: a measured section's CSV (here), a photo's outline (:mod:`workbench.tire.photo`) or the
generated profile of a tire without a measured section (:mod:`workbench.tire.generated`); the
Lagrange chains are fitted to them (:mod:`workbench.tire.lagrange`).

*Profile CSV* (points as measured on a cut section, ordered from the centre plane to the bead;
``#`` lines are comments, and one that says "synthetic" labels the points as not measured)::

    profile,piece,r_mm,z_mm
    outer,1,228.6,0.0
    ...
    inner,3,127.0,80.2
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.columns import split_unit
from ..records import Record, write_atomic
from ..units import to_si


@dataclasses.dataclass(frozen=True)
class ProfileSamples(Record):
    """Sample points of a cut section, grouped in pieces: lists of (m, 2) arrays (r_m, z_m)."""

    outer: tuple[np.ndarray, ...]
    inner: tuple[np.ndarray, ...]
    synthetic: bool = False
    source: str = ""


def read_profile_csv(path: str | Path) -> ProfileSamples:
    """Read ``profile,piece,r_<unit>,z_<unit>`` rows (see the module docstring)."""
    path = Path(path)
    try:
        text = path.read_text().splitlines()
    except FileNotFoundError:
        raise InputError("profile file not found", path=path) from None
    lines = [(n, ln) for n, ln in enumerate(text, start=1) if ln.strip() and not ln.startswith("#")]
    synthetic = any(ln.startswith("#") and "synthetic" in ln.lower() for ln in text)
    if len(lines) < 2:
        raise InputError("no sample points (expected a header line and rows)", path=path)
    head_line, head = lines[0]
    header = [h.strip() for h in head.split(",")]
    cols = {split_unit(h)[0]: (i, split_unit(h)[1]) for i, h in enumerate(header)}
    for need in ("profile", "piece", "r", "z"):
        if need not in cols:
            raise InputError(f"missing column '{need}' (have {', '.join(header)}; expected "
                             "profile,piece,r_mm,z_mm)", path=path, line=head_line)
    for q in ("r", "z"):
        if cols[q][1] is None:
            raise InputError(f"column '{q}' needs a length unit suffix, e.g. {q}_mm", path=path, line=head_line)
    groups: dict[tuple[str, int], list] = {}
    for n, ln in lines[1:]:
        cells = [c.strip() for c in ln.split(",")]
        if len(cells) < len(header):
            raise InputError(f"expected {len(header)} fields, found {len(cells)}", path=path, line=n)
        which = cells[cols["profile"][0]]
        if which not in ("outer", "inner"):
            raise InputError(f"profile must be 'outer' or 'inner', found '{which}'", path=path, line=n)
        try:
            piece = int(cells[cols["piece"][0]])
            r = to_si(float(cells[cols["r"][0]]), cols["r"][1], "length")
            z = to_si(float(cells[cols["z"][0]]), cols["z"][1], "length")
        except ValueError:
            raise InputError("piece must be an integer and r, z numbers", path=path, line=n) from None
        except InputError as exc:                       # a unit of the wrong dimension
            raise InputError(exc.message, path=path, line=head_line) from None
        groups.setdefault((which, piece), []).append((r, z))
    out = {}
    for which in ("outer", "inner"):
        pieces = sorted(p for w, p in groups if w == which)
        if pieces != list(range(1, len(pieces) + 1)) or not pieces:
            raise InputError(f"{which} pieces must be numbered 1..n, found {pieces}", path=path)
        out[which] = tuple(np.asarray(groups[(which, p)]) for p in pieces)
    return ProfileSamples(outer=out["outer"], inner=out["inner"], source=str(path), synthetic=synthetic)


def write_profile_csv(samples: ProfileSamples, path: str | Path) -> Path:
    rows = ["profile,piece,r_mm,z_mm"]
    for which in ("outer", "inner"):
        for k, pts in enumerate(getattr(samples, which), start=1):
            rows += [f"{which},{k},{r * 1e3:.5f},{z * 1e3:.5f}" for r, z in pts]
    head = "# synthetic: generated from the tire's dimensions\n" if samples.synthetic else ""
    return write_atomic(path, head + "\n".join(rows) + "\n")


def split_by_arc_length(curve: np.ndarray, pieces: int, points_per_piece: int) -> tuple[np.ndarray, ...]:
    """A polyline cut into ``pieces`` of equal arc length, each resampled at ``points_per_piece``
    points (the first of one piece is the last of the one before)."""
    cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(curve, axis=0), axis=1))])
    edges = np.linspace(0, cum[-1], pieces + 1)
    return tuple(np.column_stack([np.interp(np.linspace(a, b, points_per_piece), cum, curve[:, j])
                                  for j in (0, 1)]) for a, b in zip(edges[:-1], edges[1:]))
