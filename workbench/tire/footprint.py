"""The footprint of the tire on the road plane, static or rolling: its area, half length and half
width resolved inside the elements, and its centre and shoulder contact pressures (figures 5.10
and 6.12).

One definition serves the static load-deflection test (:mod:`workbench.tire.deflect`) and the
rolling contact maps (:mod:`workbench.tire.roll`). Positions are the deformed contact candidates'
(the ``tread_surface`` nodes) in SAE tire axes: X forward, Y along the axle, the contact centre
(the road point below the axle) at X = Y = 0.

* extent (:func:`footprint_extent`): on each tread-surface quadrilateral the signed penetration g
  is bilinear in (xi, eta), and the footprint is where g > 0, sampled at 16 x 16 midpoints per
  face: area = sum over the points in contact of |det J| dxi deta, half length a = their largest
  |X|, half width b = their largest |Y|. A nodal sum (tributary area of the nodes in contact,
  their largest |X| and |Y|) moves in whole elements: 20 mm steps along a 5 deg ring;
* centre pressure: the mean nodal pressure over the nodes in contact within a quarter of the
  half length and of the half width of the contact centre, |X| <= a / 4 and |Y| <= b / 4;
* shoulder pressure: the mean over the nodes in contact with |X| <= a / 4 and |Y| >= 3 b / 4.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..records import Record


@dataclasses.dataclass(frozen=True)
class Footprint(Record):
    """The footprint of one state (module docstring); NaN pressures where no node is in contact
    in the centre or shoulder window."""

    centre_pressure_Pa: float
    area_m2: float
    half_length_m: float
    half_width_m: float
    shoulder_pressure_Pa: float


def footprint_extent(xy_m: np.ndarray, penetration_m: np.ndarray, faces: np.ndarray,
                     samples: int = 16) -> tuple[float, float, float]:
    """Area, half length (|X|) and half width (|Y|) of the footprint, resolved inside the
    elements (module docstring): ``faces`` index the nodes' current plane positions ``xy_m``
    and their signed penetrations ``penetration_m``, sampled at ``samples`` x ``samples``
    midpoints per face."""
    t = (np.arange(samples) + 0.5) / samples * 2 - 1
    xi, eta = (v.ravel() for v in np.meshgrid(t, t))
    n = 0.25 * np.array([(1 - xi) * (1 - eta), (1 + xi) * (1 - eta), (1 + xi) * (1 + eta),
                         (1 - xi) * (1 + eta)])                               # (4, q)
    dxi = 0.25 * np.array([-(1 - eta), 1 - eta, 1 + eta, -(1 + eta)])
    deta = 0.25 * np.array([-(1 - xi), -(1 + xi), 1 + xi, 1 - xi])
    x, g = xy_m[faces], penetration_m[faces]                                 # (k, 4, 2), (k, 4)
    inside = np.einsum("kc,cq->kq", g, n) > 0
    if not inside.any():
        return 0.0, 0.0, 0.0
    jx, je = np.einsum("kcd,cq->kqd", x, dxi), np.einsum("kcd,cq->kqd", x, deta)
    det = np.abs(jx[..., 0] * je[..., 1] - jx[..., 1] * je[..., 0])
    pts = np.einsum("kcd,cq->kqd", x, n)[inside]
    area = float(np.sum(det[inside]) * (2.0 / samples) ** 2)
    return area, float(np.abs(pts[:, 0]).max()), float(np.abs(pts[:, 1]).max())


def measure_footprint(pressure_Pa: np.ndarray, position_m: np.ndarray, penetration_m: np.ndarray,
                      faces: np.ndarray) -> Footprint:
    """The :class:`Footprint` of the contact candidates' nodal pressures, deformed positions (n,
    3) and signed penetrations, ``faces`` the tread-surface quadrilaterals as indices into them."""
    on = pressure_Pa > 0
    if not on.any():
        return Footprint(float("nan"), 0.0, 0.0, 0.0, float("nan"))
    area, a, b = footprint_extent(position_m[:, :2], penetration_m, faces)
    strip = on & (np.abs(position_m[:, 0]) <= a / 4)       # across the footprint at its centre
    centre = strip & (np.abs(position_m[:, 1]) <= b / 4)
    shoulder = strip & (np.abs(position_m[:, 1]) >= 3 * b / 4)

    def mean(where):
        return float(pressure_Pa[where].mean()) if where.any() else float("nan")

    return Footprint(mean(centre), area, a, b, mean(shoulder))


def contact_footprint(contact, tread_faces: np.ndarray, u_m: np.ndarray,
                      plane_advance_m: float) -> tuple[np.ndarray, np.ndarray, Footprint]:
    """The contact state of displacements ``u_m`` (n_nodes, 3) with the road plane advanced by
    ``plane_advance_m``: the nodal pressures and deformed positions of the ``contact``'s
    candidates (a :class:`~workbench.fe.contact.PlaneContact`) and their :class:`Footprint`,
    ``tread_faces`` the tread-surface quadrilaterals (mesh node indices)."""
    p = contact.pressures_Pa(u_m, plane_advance_m)
    pos = contact.nodes_m[contact.nodes] + u_m[contact.nodes]
    local = np.full(len(contact.nodes_m), -1)
    local[contact.nodes] = np.arange(len(contact.nodes))
    return p, pos, measure_footprint(p, pos, contact.penetration_m(u_m, plane_advance_m),
                                     local[tread_faces])
