"""The reference engine of :class:`~workbench.fe.model.FEModel`: the body as SfePy terms.

* hyperelastic card -> ``dw_tl_he_genyeoh`` (the I1bar powers of neo-Hookean, Yeoh, in one
  term; Mooney-Rivlin adds ``dw_tl_he_mooney_rivlin`` for C01) in the mixed u-p form with an element-constant pressure (Q1-P0):
  ``dw_tl_bulk_pressure`` (S_vol = -p J C^-1) and the constraint int q (J - 1) + int q p / K = 0
  (``dw_tl_volume``, ``dw_integrate``, ``dw_dot``);
* linear elastic card -> ``dw_tl_he_svk`` (ours, :mod:`workbench.fe.terms`);
* every rebar ply -> one ``dw_tl_rebar`` (ours) over the plies' host cells.

Slower than :class:`~workbench.fe.kernel.HexKernel` (SfePy's generic element kernel and
assembly, one pass per term) and kept as its check: tests/test_fe_tangent.py compares the two.
SfePy orders its variables by set iteration (varies between runs); residuals and tangents are
permuted to the FEModel layout.
"""

from __future__ import annotations

import numpy as np

from .body import genyeoh_coefficients, ply_arrays
from .sfepy_env import sfepy

INTEGRAL_ORDER = 2   # 2 x 2 x 2 Gauss points on trilinear hexahedra


class SfepyBody:
    def __init__(self, body, pressure_cells: np.ndarray):
        sfepy()
        # heavy (SfePy, seconds): only for the reference engine
        from sfepy.discrete import Equation, Equations, FieldVariable, Function, Integral, Material, Problem
        from sfepy.discrete.fem import FEDomain, Field
        from sfepy.terms import Term

        self.cord_scale = 1.0
        mesh = body.mesh
        domain = FEDomain("domain", mesh.to_sfepy())
        omega = domain.create_region("Omega", "all")
        regions = {name: domain.create_region(f"R{i}", f"cells of group {i + 1}")
                   for i, name in enumerate(mesh.region_names) if len(mesh.region_cells(name))}

        def union(label, names):
            if len(names) == len(mesh.region_names):
                return omega
            if len(names) == 1:
                return regions[names[0]]
            return domain.create_region(label, " +c ".join(f"r.{regions[n].name}" for n in names))

        field_u = Field.from_args("displacement", np.float64, "vector", omega, approx_order=1)
        if not np.array_equal(field_u.vertex_remap, np.arange(mesh.n_nodes)):
            raise RuntimeError("SfePy displacement DOFs are not in node order")
        u = FieldVariable("u", "unknown", field_u)
        v = FieldVariable("v", "test", field_u, primary_var_name="u")
        variables = [u, v]
        integral = Integral("i", order=INTEGRAL_ORDER)
        hyper = [n for n in regions if body.materials[n].is_hyperelastic]
        if hyper:
            field_p = Field.from_args("pressure", np.float64, "scalar",
                                      union("Rubber", hyper), approx_order=0)
            p = FieldVariable("p", "unknown", field_p)
            q = FieldVariable("q", "test", field_p, primary_var_name="p")
            variables += [p, q]
        groups: dict[str, list[str]] = {}
        for name in regions:
            groups.setdefault(body.materials[name].to_json(), []).append(name)
        balance, volume = [], []
        for i, names in enumerate(groups.values()):
            card, reg = body.materials[names[0]], union(f"M{i}", names)
            if card.is_hyperelastic:
                genyeoh, kappa = genyeoh_coefficients(card)
                mat = Material(f"m{i}", par=np.array([genyeoh]), kappa=kappa,
                               inv_bulk=1.0 / card.bulk_modulus_Pa)
                balance += [Term.new(f"dw_tl_he_genyeoh(m{i}.par, v, u)", integral, reg,
                                     **{f"m{i}": mat}, v=v, u=u),
                            Term.new("dw_tl_bulk_pressure(v, u, p)", integral, reg, v=v, u=u, p=p)]
                if kappa:
                    balance.append(Term.new(f"dw_tl_he_mooney_rivlin(m{i}.kappa, v, u)", integral,
                                            reg, **{f"m{i}": mat}, v=v, u=u))
                volume += [Term.new("dw_tl_volume(q, u)", integral, reg, q=q, u=u),
                           Term.new("dw_integrate(q)", integral, reg, q=q) * -1.0,
                           Term.new(f"dw_dot(m{i}.inv_bulk, q, p)", integral, reg,
                                    **{f"m{i}": mat}, q=q, p=p)]
            else:
                E, nu = card.parameters["E"], card.parameters["nu"]
                mat = Material(f"m{i}", lam=E * nu / ((1 + nu) * (1 - 2 * nu)),
                               mu=E / (2 * (1 + nu)))
                balance.append(Term.new(f"dw_tl_he_svk(m{i}.lam, m{i}.mu, v, u)", integral, reg,
                                        **{f"m{i}": mat}, v=v, u=u))
        if body.plies:
            names = list(dict.fromkeys(pl.region for pl in body.plies))
            cells = np.sort(np.concatenate([mesh.region_cells(n) for n in names]))
            k, a0, flag = ply_arrays(mesh, cells, body.plies)
            mat = Material("plies", function=Function("plies_values", self._ply_values(
                cells, k, a0, flag)))
            balance.append(Term.new("dw_tl_rebar(plies.k, plies.a0, plies.flag, v, u)", integral,
                                    union("Plies", names), plies=mat, v=v, u=u))
        eqs = [Equation("balance", sum(balance[1:], balance[0]))]
        if volume:
            eqs.append(Equation("volume", sum(volume[1:], volume[0])))
        self.problem = Problem("body", equations=Equations(eqs), active_only=True)
        self.problem.time_update(create_matrix=True)
        self.problem.update_materials(verbose=False)
        self.problem.equations.variables.init_state()
        self._ev = self.problem.get_evaluator()
        indx = self.problem.equations.variables.adi.indx
        parts = [np.arange(indx["u"].start, indx["u"].stop)]
        if "p" in indx:
            parts.append(np.arange(indx["p"].start, indx["p"].stop))
        perm = np.concatenate(parts)
        self._perm = None if np.array_equal(perm, np.arange(len(perm))) else perm
        # the TL family data ask for the *saved* reference mapping and, finding none, rebuild
        # it at every evaluation: build it once and save it
        self.residual(np.zeros(3 * mesh.n_nodes + len(pressure_cells)))
        for field in self.problem.fields.values():
            if hasattr(field, "mappings0"):
                field.save_mappings()

    def _ply_values(self, cells, k, a0, flag):
        """SfePy material function: per quadrature point cord values on ``cells``."""

        def values(ts, coors, mode=None, **kw):
            if mode != "qp":
                return None
            n_qp = len(coors) // len(cells)
            return {"k": self.cord_scale * np.repeat(k, n_qp)[:, None, None],
                    "a0": np.repeat(a0, n_qp, axis=0)[:, :, None],
                    "flag": np.repeat(flag.astype(float), n_qp)[:, None, None]}

        return values

    def _to_sfepy(self, x):
        x = np.array(x, float)
        if self._perm is None:
            return x
        out = np.empty_like(x)
        out[self._perm] = x
        return out

    def residual(self, x: np.ndarray, cord_scale: float = 1.0) -> np.ndarray:
        if cord_scale != self.cord_scale:
            self._set_cord_scale(cord_scale)
        try:
            r = np.asarray(self._ev.eval_residual(self._to_sfepy(x)))
        finally:
            if self.cord_scale != 1.0:
                self._set_cord_scale(1.0)
        return r if self._perm is None else r[self._perm]

    def tangent(self, x: np.ndarray):
        K = self._ev.eval_tangent_matrix(self._to_sfepy(x)).tocsr()
        return K if self._perm is None else K[self._perm][:, self._perm]

    def _set_cord_scale(self, scale: float) -> None:
        self.cord_scale = scale
        self.problem.update_materials(mode="force", verbose=False)
