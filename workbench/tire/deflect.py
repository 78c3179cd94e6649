"""Static load-deflection of the FE tire on a rigid plate (section 5.2.2, table 5.2).

*Protocol* (:func:`deflect`): the 3D model of ``workbench.tire.model``; step 1 inflate; step 2 the rigid
plane (frictionless penalty contact on ``tread_surface``, ``workbench.fe.contact``) brought from
first touch into contact by displacement control; step 3 the load set to a preload of 3 lbf by
load control (the plane position an unknown); steps 4-5 loaded to 50 lbf and on to the maximum
load in 50 lbf steps, the study's output loads (``mode="load"``: the load is prescribed, the
plane position an unknown), or the plane advanced by displacement control (``mode="displacement"``:
the plane position prescribed, the load the reaction), each advance chosen by
:func:`land_on_load` so that the step ends within LANDING_TOLERANCE_N (0.25 lbf) of the same
output load. Both modes so trace one equilibrium curve through the same load points (frictionless,
hyperelastic, static: the path does not matter), and any spring-rate regression sees the same
points in both; the like-for-like comparison is :func:`deflect_spring_rate` of both loading paths
over one explicit load range. The wheel centre (rim) is fixed, so the deflection is the plane's
advance from first touch. Spring rate (:func:`deflect_spring_rate`): the regression over the
linear region of ``workbench.metrics.spring_rate`` (figure 5.5); where its automatic test finds
no straight upper range, the regression over table 5.2's load-control range, 50 lbf to the
maximum (:func:`regression_range_N`, ``regression = "fixed"``; :func:`fixed_range_spring_rate`,
the range every like-for-like comparison uses). Also the contact pressure map and footprint at
each load (figure 5.10; area, half length and width, centre and shoulder pressure by
:mod:`workbench.tire.footprint`) and the sidewall maximum-principal Green strain (figure 5.8).
Pressures run in parallel processes. What the FE curve's shape comes from (the footprint's
growth over the rounded crown) is measured in ``benchmarks/tire_spring_rate.py``.

A case that does not converge raises :class:`~workbench.errors.SolverError` naming the step,
the load and the residual; result files are written only after every case converged.
"""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ..errors import InputError, SolverError
from ..fe.contact import PlaneSystem
from ..fe.mesh import HexMesh
from ..fe.solver import Dirichlet, LoadPath
from ..io.loaddeflection import LoadDeflectionTest
from ..metrics.difference import difference_percent
from ..metrics.spring_rate import SpringRate, spring_rate
from ..parallel import SweepOptions
from ..records import Provenance, Record, to_plain
from ..units import from_si, parse_quantity
from .footprint import Footprint, contact_footprint
from .mass import tire_mass
from .model import (CONTACT_PENALTY_PA_PER_M, TireFE, TireModel, advance, build_tire, inflated_path,
                    iterations_per_step, loose_steps, pressure_load, rim_bcs, road_contact, tire_mesh)
from .section import REGIONS

PRELOAD_N = parse_quantity("3 lbf", "force")       # table 5.2, step 3
FIRST_LOAD_N = parse_quantity("50 lbf", "force")   # table 5.2, step 4
LOAD_STEP_N = parse_quantity("50 lbf", "force")    # output interval to the maximum load (the
                                                   # study's: 50 ... 250 lbf, section 5.2.2)
INITIAL_CONTACT_M = 0.5e-3                # step 2: plane advance past first touch
LANDING_TOLERANCE_N = 0.005 * LOAD_STEP_N  # displacement control ends its steps within 1.1 N
                                          # (0.25 lbf) of the output loads
LANDING_AIM = 0.75                        # first try per step: this fraction of the load gap
LANDING_MAX_SOLVES = 8                    # solves per output load before giving up
# the ring of the spring-rate sweep: 5 deg elements over +/-25 deg round the contact centre
# (the footprint at 250 lbf, 10 psi reaches about +/-20 deg), 30 deg elsewhere (27 positions)
SWEEP_MESH = {"contact_half_angle_rad": np.radians(25.0), "contact_element_angle_rad": np.radians(5.0),
              "coarse_element_angle_rad": np.radians(30.0)}
SIDEWALL_REGIONS = ("sidewall_top", "sidewall_middle", "sidewall_root")


@dataclasses.dataclass(frozen=True)
class LoadDeflectionCase(Record):
    """One inflation pressure: the loading path, its spring rate and the contact / strain state
    at the maximum load."""

    pressure_Pa: float
    control: str                          # "load" | "displacement"
    load_N: np.ndarray
    deflection_m: np.ndarray
    spring_rate_N_per_m: float
    r2: float
    linear_range_N: tuple[float, float]
    regression: str                       # "auto" (linear region found) | "fixed" (50 lbf to max)
    centre_pressure_Pa: np.ndarray        # contact centre pressure at each load (Footprint)
    footprint_area_m2: np.ndarray         # at each load
    footprint_half_length_m: np.ndarray   # at each load
    footprint_half_width_m: np.ndarray    # at each load
    shoulder_pressure_Pa: np.ndarray      # at each load (Footprint)
    contact_x_m: np.ndarray               # contact candidates at the maximum load: position,
    contact_y_m: np.ndarray
    contact_pressure_Pa: np.ndarray       # pressure (figure 5.10)
    sidewall_max_principal_strain: float  # largest over the sidewall at the maximum load
    sidewall_strain_by_angle: np.ndarray  # (ring position, largest Green max-principal strain)
    ring_theta_rad: np.ndarray
    n_dofs: int
    iterations_per_step: tuple[int, ...]
    time_s: float
    loose_steps: tuple[dict, ...] = ()    # steps accepted above the Newton tolerance, by phase

    def loading_test(self) -> LoadDeflectionTest:
        """The loading path as a LoadDeflectionTest (:func:`virtual_test`)."""
        return virtual_test(self.pressure_Pa, self.control, self.load_N, self.deflection_m)


@dataclasses.dataclass(frozen=True)
class LoadDeflectionResult(Record):
    """The virtual static load-deflection test at several pressures (section 5.2.2)."""

    cases: tuple[LoadDeflectionCase, ...]
    mass_kg: float
    engine: str = "kernel"                # the FE engine that solved it (FEModel's)
    cards: dict = dataclasses.field(default_factory=dict)    # TireModel.card_summary()
    files: tuple[str, ...] = ()           # VTU per pressure
    provenance: Provenance = dataclasses.field(default_factory=Provenance)

    def summary(self) -> dict:
        """The JSON of ``workbench tire deflect``."""
        return {"cases": [{"pressure_Pa": float(c.pressure_Pa),
                           "load_N": [float(v) for v in c.load_N],
                           "deflection_m": [float(v) for v in c.deflection_m],
                           "spring_rate_N_per_m": float(c.spring_rate_N_per_m),
                           "r2": float(c.r2), "regression": c.regression,
                           "regression_range_N": [float(v) for v in c.linear_range_N],
                           "footprint": to_plain({
                               "area_m2": c.footprint_area_m2,
                               "half_length_m": c.footprint_half_length_m,
                               "half_width_m": c.footprint_half_width_m,
                               "centre_pressure_Pa": c.centre_pressure_Pa,
                               "shoulder_pressure_Pa": c.shoulder_pressure_Pa}),
                           "loose_steps": list(c.loose_steps)} for c in self.cases],
                "mass_kg": float(self.mass_kg), "engine": self.engine, "cards": self.cards}


class _Probe:
    """Reads the load, deflection and contact state of a PlaneSystem state vector."""

    def __init__(self, fe: TireFE, system):
        self.fe, self.system = fe, system

    def u(self, x):
        return self.system.body_state(x)[: self.fe.model.n_u].reshape(-1, 3)

    def load_deflection(self, x):
        d = float(x[self.system.plane_dof])
        return self.system.contact.force_N(self.u(x), d), d

    def contact_state(self, x) -> tuple[np.ndarray, np.ndarray, Footprint]:
        """Nodal pressures and positions of the contact candidates, and their footprint."""
        return contact_footprint(self.system.contact, self.fe.mesh.face_sets["tread_surface"], self.u(x),
                                 float(x[self.system.plane_dof]))


def _sidewall_strain(fe: TireFE, x_body: np.ndarray):
    """Max-principal Green strain per cell; the largest over the sidewall per ring position."""
    E = fe.model.green_strain(x_body)
    e1 = np.linalg.eigvalsh(E)[:, -1]

    side = np.isin(fe.mesh.cell_region, [REGIONS.index(r) for r in SIDEWALL_REGIONS])
    by_pos = np.full(int(fe.mesh.cell_position.max()) + 1, np.nan)
    np.fmax.at(by_pos, fe.mesh.cell_position[side], e1[side])
    return e1, by_pos


def _load_levels(max_load_N: float) -> np.ndarray:
    """Output loads after the preload: 50 lbf, then every 50 lbf, and the maximum (table 5.2)."""
    if max_load_N <= FIRST_LOAD_N:
        raise InputError(f"maximum load must exceed 50 lbf ({FIRST_LOAD_N:.1f} N), got {max_load_N:.1f} N")
    levels = np.arange(FIRST_LOAD_N, max_load_N - 1e-9, LOAD_STEP_N)
    return np.append(levels, max_load_N)


def regression_range_N(max_load_N: float) -> tuple[float, float]:
    """Table 5.2's load-control range, 50 lbf to the maximum, with 1 % margins (the output
    loads meet their targets to the Newton tolerance, or to LANDING_TOLERANCE_N)."""
    return 0.99 * FIRST_LOAD_N, 1.01 * max_load_N


def virtual_test(pressure_Pa: float, control: str, load_N, deflection_m) -> LoadDeflectionTest:
    """An FE loading path as a LoadDeflectionTest (virtual, static) for the spring-rate regression."""
    return LoadDeflectionTest(session="virtual", pressure_Pa=float(pressure_Pa), control=control,
                              condition="static", speed_m_per_s=float("nan"),
                              deflection_m=np.asarray(deflection_m), load_N=np.asarray(load_N),
                              peak_index=len(load_N) - 1)


def fixed_range_spring_rate(test: LoadDeflectionTest, max_load_N: float) -> SpringRate:
    """SpringRate of a test or loading path over table 5.2's load-control range, 50 lbf to
    ``max_load_N`` (:func:`regression_range_N`): the one range of every like-for-like rate."""
    return spring_rate(test, load_range_N=regression_range_N(max_load_N))


def deflect_spring_rate(test: LoadDeflectionTest, max_load_N: float,
                        load_range_N: tuple[float, float] | None = None) -> SpringRate:
    """SpringRate of a virtual loading path: over ``load_range_N`` if given (the like-for-like
    comparison of two paths); else the linear region of figure 5.5, and where the automatic
    test finds no straight upper range, :func:`fixed_range_spring_rate` (``method = "fixed"``)."""
    if load_range_N is not None:
        return spring_rate(test, load_range_N=load_range_N)
    try:
        return spring_rate(test)
    except InputError:
        return fixed_range_spring_rate(test, max_load_N)


def _plane_stiffness_N_per_m(path, plane_dof: int) -> float:
    """dW/dd at the converged state of ``path`` from its last tangent K. Plane prescribed
    (displacement control): K_dd + K_df dx_f with K_ff dx_f = -K_fd (the reaction's change per
    unit advance). Plane free (load control, r_d = W_contact - W): 1 / dd with K dx = e_d (the
    advance per unit load)."""
    K = path.tangent_now().tocsr()
    if np.isin(plane_dof, path.fixed):
        dx = path.linear_response(K[:, [plane_dof]].toarray().ravel())
        return float(K[plane_dof, plane_dof] + (K[plane_dof] @ dx).item())
    unit = np.zeros(K.shape[0])
    unit[plane_dof] = -1.0
    return 1.0 / float(path.linear_response(unit)[plane_dof])


class _PlaneDriver:
    """The displacement-controlled plane of :func:`land_on_load`: a LoadPath whose load factor
    is the plane advance d (m); ``stiffness_N_per_m`` is used until the path has a tangent."""

    def __init__(self, path, probe, stiffness_N_per_m: float, step_name: str):
        self.path, self.probe, self.step_name = path, probe, step_name
        self._first_stiffness = stiffness_N_per_m

    @property
    def d_m(self) -> float:
        return float(self.path.load_factor)

    @property
    def load_N(self) -> float:
        return self.probe.load_deflection(self.path.x)[0]

    def stiffness_N_per_m(self) -> float:
        if self.path.tangent_now() is None:
            return self._first_stiffness
        return _plane_stiffness_N_per_m(self.path, self.probe.system.plane_dof)

    def advance(self, d_m: float) -> None:
        advance(self.path, d_m, self.step_name, lambda lam: f"plane advance {lam * 1e3:.4g} mm")

    def save(self):
        return self.path.x.copy(), self.path.load_factor

    def restore(self, saved) -> None:
        self.path.x, self.path.load_factor = saved[0].copy(), saved[1]


def land_on_load(plane, target_N: float, tolerance_N: float = LANDING_TOLERANCE_N,
                 aim: float = LANDING_AIM, max_solves: int = LANDING_MAX_SOLVES) -> int:
    """Advance the displacement-controlled ``plane`` (d_m, load_N, stiffness_N_per_m(),
    advance(d), save(), restore()) from a converged state below ``target_N`` until its load is
    within ``tolerance_N`` of it; returns the number of solves.

    From the last converged state below the target (d_lo, W_lo), with its tangent stiffness k:
    d = d_lo + aim (W - W_lo) / k on the first solve (a stiffening curve overshoots a full
    tangent step by a share of the gap that grows with it), the full tangent step on the
    remaining, small gap (Newton on W(d)). A state past the target is not kept: the plane
    returns to (d_lo, W_lo) and advances by the secant to the overshoot (regula falsi; the
    restored state has no tangent of its own), or by the tangent step where that stays short of
    the overshoot. Every solve starts from a converged state and moves the plane forward."""
    lo = plane.save(), plane.d_m, plane.load_N
    over, restored = None, False
    for solve in range(1, max_solves + 1):
        _, d_lo, W_lo = lo
        gap = target_N - W_lo
        d = None
        if not restored:
            k = plane.stiffness_N_per_m()
            if k <= 0:
                raise SolverError(f"no positive plane stiffness at {W_lo:.1f} N ({k:.3g} N/m)")
            d = d_lo + (aim if solve == 1 else 1.0) * gap / k
        if over is not None and (d is None or d >= over[0]):
            d = d_lo + gap * (over[0] - d_lo) / (over[1] - W_lo)
        plane.advance(d)
        W = plane.load_N
        if abs(W - target_N) <= tolerance_N:
            return solve
        restored = W > target_N
        if restored:
            over = d, W
            plane.restore(lo[0])
        else:
            lo = plane.save(), d, W
    raise SolverError(f"displacement control: the load did not land within {tolerance_N:.2g} N of "
                      f"{target_N:.1f} N in {max_solves} solves (last {W:.2f} N)")


def deflect_case(tire: TireModel, pressure_Pa: float, max_load_N: float, mode: str = "load",
                 mesh_overrides: dict | None = None, inflation_steps: int = 3, fields: bool = False,
                 progress: bool = True, engine: str = "kernel"):
    """One pressure of :func:`deflect` (module docstring) on the record ``tire``; with
    ``fields`` also the arrays for the VTU (mesh, displacement, strain) as a second return
    value. Progress on stderr."""
    if mode not in ("load", "displacement"):
        raise InputError(f"mode must be 'load' or 'displacement', got '{mode}'")
    t0 = time.perf_counter()
    psi = f"{from_si(pressure_Pa, 'psi'):.3g} psi"
    bar = tqdm(desc=f"deflect {psi}", unit=" load", disable=not progress, file=sys.stderr)
    fe = build_tire(tire, "3d", mesh_overrides, engine=engine)
    inflated = inflated_path(fe, pressure_Pa, inflation_steps)
    bar.set_postfix_str("inflated")
    iterations = iterations_per_step(inflated)
    loose = loose_steps(inflated, "step 1 (inflation)")
    system = PlaneSystem(fe.model, road_contact(fe, inflated.x))
    probe = _Probe(fe, system)
    pressure = pressure_load(fe, system.n_dofs).extra(lambda lam: pressure_Pa, fixed_nodes=fe.rim_nodes)
    volume = float(fe.mesh.volumes_m3().sum())
    rim = rim_bcs(fe)

    def new_path(bcs, extra):
        return LoadPath(system, bcs, extra=extra, n_u=system.n_u + 1, volume_m3=volume)


    # step 2: initial contact by displacement control
    contact = new_path(rim + [Dirichlet([system.plane_node], 0, INITIAL_CONTACT_M)], pressure)
    contact.x = system.state_of(inflated.x, 0.0)
    advance(contact, 1.0, f"{psi}, step 2 (initial contact)",
             lambda lam: f"plane advance {lam * INITIAL_CONTACT_M * 1e3:.3g} mm")
    iterations += iterations_per_step(contact)
    loose += loose_steps(contact, "step 2 (initial contact)")
    loads, defl = [0.0], [0.0]
    last = probe.contact_state(contact.x)
    states = [last[2]]
    x = contact.x

    def record(x):
        nonlocal last
        W, d = probe.load_deflection(x)
        loads.append(W)
        defl.append(d)
        last = probe.contact_state(x)
        states.append(last[2])
        bar.update()
        bar.set_postfix_str(f"{W:.0f} N, {d * 1e3:.2f} mm")

    # step 3: preload by load control
    W0 = probe.load_deflection(x)[0]
    pre = new_path(rim, system.load_extra(lambda lam: W0 + lam * (PRELOAD_N - W0), pressure))
    pre.x = x.copy()
    advance(pre, 1.0, f"{psi}, step 3 (preload)", lambda lam: f"load {W0 + lam * (PRELOAD_N - W0):.4g} N")
    iterations += iterations_per_step(pre)
    loose += loose_steps(pre, "step 3 (preload)")
    x = pre.x
    record(x)
    levels = _load_levels(max_load_N)
    if mode == "load":        # steps 4-5 by load control
        path = new_path(rim, system.load_extra(lambda lam: PRELOAD_N + lam * (max_load_N - PRELOAD_N), pressure))
        path.x = x.copy()
        for W in levels:
            lam = (W - PRELOAD_N) / (max_load_N - PRELOAD_N)
            advance(path, lam, f"{psi}, steps 4-5 (load control)",
                     lambda lam: f"load {PRELOAD_N + lam * (max_load_N - PRELOAD_N):.4g} N")
            record(path.x)
        x = path.x
    else:                     # steps 4-5 by displacement control, each step ending at an output load
        # the Dirichlet value is lambda * 1 m: the load factor is the plane advance d (m)
        path = new_path(rim + [Dirichlet([system.plane_node], 0, 1.0)], pressure)
        path.x, path.load_factor = x.copy(), float(x[system.plane_dof])
        plane = _PlaneDriver(path, probe, _plane_stiffness_N_per_m(pre, system.plane_dof),
                             f"{psi}, steps 4-5 (displacement control)")
        for W in levels:
            land_on_load(plane, W)
            record(path.x)
        x = path.x
    iterations += iterations_per_step(path)
    loose += loose_steps(path, f"steps 4-5 ({mode} control)")
    bar.close()
    loads, defl = np.asarray(loads), np.asarray(defl)
    rate = deflect_spring_rate(virtual_test(pressure_Pa, mode, loads, defl), max_load_N)
    p, pos, _ = last
    x_body = system.body_state(x)
    e1, by_pos = _sidewall_strain(fe, x_body)
    case = LoadDeflectionCase(
        pressure_Pa=float(pressure_Pa), control=mode, load_N=loads, deflection_m=defl,
        spring_rate_N_per_m=rate.rate_N_per_m, r2=rate.r2, linear_range_N=rate.load_range_N,
        regression=rate.method,
        centre_pressure_Pa=np.array([s.centre_pressure_Pa for s in states]),
        footprint_area_m2=np.array([s.area_m2 for s in states]),
        footprint_half_length_m=np.array([s.half_length_m for s in states]),
        footprint_half_width_m=np.array([s.half_width_m for s in states]),
        shoulder_pressure_Pa=np.array([s.shoulder_pressure_Pa for s in states]),
        contact_x_m=pos[:, 0], contact_y_m=pos[:, 1], contact_pressure_Pa=p,
        sidewall_max_principal_strain=float(np.nanmax(by_pos)), sidewall_strain_by_angle=by_pos,
        ring_theta_rad=fe.mesh.theta_rad, n_dofs=system.n_dofs,
        iterations_per_step=tuple(iterations), time_s=time.perf_counter() - t0,
        loose_steps=tuple(loose))
    if not fields:
        return case
    c = system.contact
    u = probe.u(x)
    pressure_field, gap_field = np.zeros(fe.mesh.n_nodes), np.full(fe.mesh.n_nodes, np.nan)
    pressure_field[c.nodes] = p
    gap_field[c.nodes] = -c.penetration_m(u, float(x[system.plane_dof]))
    return case, {"point_data": {"displacement_m": u, "contact_pressure_Pa": pressure_field,
                                 "contact_opening_m": gap_field},
                  "cell_data": {"max_principal_green_strain": e1}}


def deflect(tire: TireModel, pressures_Pa, max_load_N: float, mode: str = "load",
            mesh_overrides: dict | None = None, sweep: SweepOptions = SweepOptions(),
            out_dir: str | Path | None = None, engine: str = "kernel") -> LoadDeflectionResult:
    """Virtual load-deflection test of the record ``tire`` at each pressure, the pressures run
    as ``sweep`` says (a Dask LocalCluster of two workers, one numerical thread each, by
    default; :class:`~workbench.parallel.SweepOptions`); spring rates. With ``out_dir``, the
    deformed tire at the maximum load as VTU per pressure (the figures:
    ``workbench.report.tire``)."""
    pressures = [float(p) for p in np.atleast_1d(pressures_Pa)]
    if not pressures:
        raise InputError("no inflation pressure given")
    args = [(tire, p, max_load_N, mode, mesh_overrides, 3, out_dir is not None, True, engine)
            for p in pressures]
    with sweep.executor(len(pressures)) as ex:
        outcomes = ex.map(deflect_case, *zip(*args))
    cases = tuple(o[0] if isinstance(o, tuple) else o for o in outcomes)
    result = LoadDeflectionResult(
        cases=cases, mass_kg=tire_mass(tire).mass_kg, engine=engine, cards=tire.card_summary(),
        provenance=tire.provenance.merged(Provenance(parameters={
            "pressures_Pa": pressures, "max_load_N": float(max_load_N), "mode": mode,
            "penalty_Pa_per_m": CONTACT_PENALTY_PA_PER_M, "engine": engine,
            "mesh_overrides": to_plain(dict(mesh_overrides or {}))})))
    if out_dir is None:
        return result

    out = Path(out_dir)
    _, mesh = tire_mesh(tire, "3d", mesh_overrides)
    hexes = HexMesh(mesh.nodes_m, mesh.cells, mesh.cell_region, REGIONS, {})
    files = [str(hexes.write_vtu(out / f"{deflect_stem(case)}.vtu", point_data=f["point_data"],
                                 cell_data=f["cell_data"])) for case, (_, f) in zip(cases, outcomes)]
    return dataclasses.replace(result, files=tuple(files))


def deflect_stem(case: LoadDeflectionCase) -> str:
    """File stem of one pressure's output files: ``deflect_<p>psi``."""
    return f"deflect_{from_si(case.pressure_Pa, 'psi'):.3g}psi"


@dataclasses.dataclass(frozen=True)
class RateComparison(Record):
    """Table 5.3 at one pressure, like for like (issue 13): the static tests' spring rates, each
    over its own automatic linear region (figure 5.5), against the FE loading path regressed
    over the same load ranges (each widened by 1 %: the FE output loads meet their targets to
    the Newton tolerance); and beside it both over one fixed range, table 5.2's load-control
    range (:func:`regression_range_N`). Rates are means over the static sessions."""

    pressure_Pa: float
    sessions: tuple[str, ...]
    test_ranges_N: tuple[tuple[float, float], ...]    # each session's own linear region
    test_N_per_m: float
    model_N_per_m: float                              # the FE path over those ranges
    fixed_range_N: tuple[float, float]                # nominal: 50 lbf to the FE's maximum load
    test_fixed_N_per_m: float
    model_fixed_N_per_m: float

    def summary(self) -> dict:
        """Plain values with the methods and ranges named."""
        return {"pressure_Pa": self.pressure_Pa, "sessions": list(self.sessions),
                "tests_own_range": {
                    "method": "each static test over its own automatic linear region (fig. 5.5); the FE path "
                              "regressed over the same load range",
                    "load_ranges_N": [list(r) for r in self.test_ranges_N],
                    "test_N_per_m": self.test_N_per_m, "model_N_per_m": self.model_N_per_m,
                    "error_percent": difference_percent(self.model_N_per_m, self.test_N_per_m)},
                "fixed_range": {
                    "method": "test and FE regressed over one fixed range (table 5.2's load-control "
                              "range, 50 lbf to the maximum load)",
                    "load_range_N": list(self.fixed_range_N),
                    "test_N_per_m": self.test_fixed_N_per_m, "model_N_per_m": self.model_fixed_N_per_m,
                    "error_percent": difference_percent(self.model_fixed_N_per_m, self.test_fixed_N_per_m)}}


def compare_rates(case: LoadDeflectionCase, tests, rates) -> RateComparison:
    """:class:`RateComparison` of one FE ``case`` with the static ``tests`` at its pressure and
    their automatic ``rates`` (SpringRate records, same order)."""
    if not tests:
        raise InputError(f"no static test at {from_si(case.pressure_Pa, 'psi'):.3g} psi to compare with")
    max_load = float(case.load_N[-1])
    fe = case.loading_test()
    own = [deflect_spring_rate(fe, max_load, (0.99 * r.load_range_N[0], 1.01 * r.load_range_N[1])).rate_N_per_m
           for r in rates]
    return RateComparison(
        pressure_Pa=float(case.pressure_Pa), sessions=tuple(t.session for t in tests),
        test_ranges_N=tuple(tuple(r.load_range_N) for r in rates),
        test_N_per_m=float(np.mean([r.rate_N_per_m for r in rates])), model_N_per_m=float(np.mean(own)),
        fixed_range_N=(FIRST_LOAD_N, max_load),
        test_fixed_N_per_m=float(np.mean([fixed_range_spring_rate(t, max_load).rate_N_per_m for t in tests])),
        model_fixed_N_per_m=fixed_range_spring_rate(fe, max_load).rate_N_per_m)
