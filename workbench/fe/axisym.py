"""Symmetry constraints of thin sectors: the axisymmetric wedge and the spherical sector.

SfePy has no rotated (cyclic) periodicity, so a wedge of a body of revolution gets its symmetry
here, as linear ties ``x[dofs] = c * x[master]`` that the Newton driver eliminates
(:class:`workbench.fe.solver.Tie`).

*Axisymmetric wedge* about the axle Y (the tire's SAE axes: a node at angle theta sits at
(r sin theta, y, r cos theta)): an axisymmetric displacement has no hoop part and is the same at
every angle, u = u_r e_r(theta) + u_y e_y with e_r = (sin theta, 0, cos theta). For each section
node with images a (face 0, angle theta_a) and b (face 1, theta_b) the free unknowns are
u_Z^a = u_r cos theta_a and u_Y^a = u_y; the ties are

    u_X^a = tan(theta_a) u_Z^a,  u_X^b = sin(theta_b)/cos(theta_a) u_Z^a,
    u_Z^b = cos(theta_b)/cos(theta_a) u_Z^a,  u_Y^b = u_Y^a,

i.e. the face nodes' displacements are rotations of one (u_r, u_y) pair: the hoop DOFs are
eliminated. *Spherical sector*: every node's displacement along its position vector from the
centre, u = u_R e_R (the symmetry of a sphere under internal pressure).

Dirichlet DOFs must not be tied (DESIGN.md: linear-combination BCs must not share DOFs with
Dirichlet regions): a tie whose master is fixed is dropped when all its dependents are fixed
too (they already move together, e.g. rim nodes held at zero), and refused otherwise.
"""

from __future__ import annotations

import numpy as np

from .solver import Tie


def _tie(master: int, dofs: list[int], coefficients: list[float], fixed: set[int]) -> Tie | None:
    keep = [(d, c) for d, c in zip(dofs, coefficients) if d not in fixed]
    if master in fixed:
        if keep:
            raise ValueError(f"tie master dof {master} is fixed but dependents {[d for d, _ in keep]} "
                             "are free: fix the whole node set or none of it")
        return None
    if not keep:
        return None
    return Tie(dofs=np.array([d for d, _ in keep]), master=int(master),
               coefficients=np.array([c for _, c in keep]))


def wedge_ties(nodes_m: np.ndarray, face_0: np.ndarray, face_1: np.ndarray,
               fixed_dofs=()) -> list[Tie]:
    """Ties making the wedge between two meridian faces axisymmetric about Y (module docstring).

    ``face_0[i]`` and ``face_1[i]`` are the two images of one section node; ``fixed_dofs`` the
    Dirichlet DOFs (full-vector indices 3 node + component).
    """
    fixed = set(int(d) for d in np.asarray(fixed_dofs, int).ravel())
    X = np.asarray(nodes_m, float)
    ties = []
    for a, b in zip(np.asarray(face_0, int), np.asarray(face_1, int)):
        th_a = np.arctan2(X[a, 0], X[a, 2])
        th_b = np.arctan2(X[b, 0], X[b, 2])
        if abs(np.cos(th_a)) < 0.5:
            raise ValueError("wedge faces must lie within 60 deg of theta = 0 (the Z axis)")
        radial = _tie(3 * a + 2, [3 * a, 3 * b, 3 * b + 2],
                      [np.tan(th_a), np.sin(th_b) / np.cos(th_a), np.cos(th_b) / np.cos(th_a)], fixed)
        axial = _tie(3 * a + 1, [3 * b + 1], [1.0], fixed)
        ties += [t for t in (radial, axial) if t is not None]
    return ties


def radial_ties(nodes_m: np.ndarray, nodes: np.ndarray, centre_m=(0.0, 0.0, 0.0),
                fixed_dofs=()) -> list[Tie]:
    """Ties u = u_R e_R at ``nodes`` (e_R from ``centre_m`` to the node): the spherical sector.

    The master is the component along which e_R is largest; the others follow it.
    """
    fixed = set(int(d) for d in np.asarray(fixed_dofs, int).ravel())
    ties = []
    for n in np.asarray(nodes, int):
        e = np.asarray(nodes_m[n], float) - np.asarray(centre_m, float)
        m = int(np.argmax(np.abs(e)))
        others = [c for c in range(3) if c != m]
        t = _tie(3 * n + m, [3 * n + c for c in others], [e[c] / e[m] for c in others], fixed)
        if t is not None:
            ties.append(t)
    return ties
