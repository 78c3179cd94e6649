"""Steady-state rolling of the FE tire: free rolling, cornering and drive/brake (study ch. 6).

The procedure of section 6.5 on the 3D tire of a :class:`~workbench.tire.model.TireModel`, with
the FE layer's steady-state transport (:mod:`workbench.fe.rolling`; the tire gives it plain
arrays: each node's ring ``node_ring`` and angle ``theta_rad[node_position]``):

1. inflate (:func:`~workbench.tire.model.inflated_path`);
2. static footprint at the wheel load, mu = 0: the road plane brought into contact by
   displacement control (INITIAL_CONTACT_M), then load control to W (the plane an unknown);
3. rolling at the road speed V (25 mph): the spin starts at omega = -V / (R - (R - R_L) / 3)
   (forward rolling about the SAE Y axle: the material in the footprint moves to -X; the rule
   of thumb for R_e, R the unloaded radius), friction ramped from 0 to
   mu inside the first rolling step at a wide slip tolerance F_f = 0.05, then F_f continued
   down (to SLIP_TOLERANCE = 5e-4 after the free-rolling search; ROLLING.md: about 2 % low in
   cornering stiffness);
4. free rolling: omega_0 of zero axle torque by the secant method
   (:func:`~workbench.fe.rolling.free_rolling`), first at F_f = 5e-3 (SEARCH_SLIP_TOLERANCE:
   its secant steps stay inside the law's width, measured 99 Newton iterations for the search at
   5e-4 alone), then F_f continued down at that spin and the secant refined with small steps;
   R_e = V / |omega_0| (eq. 6.2); R_L the axle height over the road plane;
5. cornering: continuation in slip angle from the free-rolling state at omega_0 (the road
   velocity -V (cos alpha, sin alpha, 0)), outward on each side of zero (warm starts);
6. drive/brake: continuation in slip ratio at alpha = 0, omega from the slip ratio: flat-track
   SR = omega R_L / V - 1 (eq. 6.4, ``definition="loaded"``) or SAE S_X = omega R_e / V - 1
   (eq. 6.3, ``"sae"``); both are reported at every point. S_X = 0 is the free-rolling point;
   SR = 0 (omega R_L = V) is not, and is solved like any other slip.

Forces and moments of the road on the tire in SAE J670 tire axes (X forward, Y right, Z down;
zero camber: the wheel axes), about the contact centre (the point of the road plane below the
axle): Fz < 0 under load, Fy opposes the slip angle, Fx > 0 drives. Stiffnesses are the slopes
at zero slip of table 6.4 (:func:`~workbench.metrics.slip.slope_at_zero` over |slip angle| <=
2 deg and |slip ratio| <= 0.03: a cubic least-squares fit where five points lie in the window,
else a straight line through the points in it, for -h, 0, h the central difference; none
without a point on each side of zero in it): cornering stiffness -dFy/dalpha (N/deg), aligning
stiffness dMz/dalpha (N m/deg), pneumatic trail -dMz/dFy, longitudinal stiffness |dFx/dslip|
(N per unit slip, of the sweep's definition).

mu is given with its source (the command line, or the flat-track data's apparent peak Fy/Fz);
both travel in every result. Inertia (centrifugal load and the omega^2 streamline term) is on by
default. A sweep point that does not converge is listed in ``RollingResult.failed`` with its
message, and so are the points beyond it on the same side (continuation reaches them only
through it); the other side and the other sweep go on. A failure before the sweeps (the static
footprint, the friction ramp, free rolling) raises SolverError.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ..errors import InputError, SolverError
from ..fe.contact import PlaneSystem
from ..fe.mesh import HexMesh
from ..fe.rolling import (RollingPath, RollingState, SteadyRolling, free_rolling, lumped_masses_kg,
                          road_velocity)
from ..fe.solver import Dirichlet, LoadPath
from ..metrics.slip import SLIP_ANGLE_WINDOW_DEG, SLIP_RATIO_WINDOW, slope_at_zero
from ..records import Provenance, Record
from ..units import from_si, parse_quantity
from .deflect import INITIAL_CONTACT_M
from .footprint import Footprint, contact_footprint
from .model import TireModel, advance, build_tire, inflated_path, pressure_load, rim_bcs, road_contact
from .section import REGIONS

ROAD_SPEED_M_S = parse_quantity("25 mph", "velocity")   # the flat-track tests' 25 mph (section 6.2)
SLIP_TOLERANCE = 5e-4                        # F_f of g = 2 F_f omega R (ROLLING.md: <= 5e-4)
WIDE_SLIP_TOLERANCE = 0.05                   # F_f of the friction ramp, continued down from it
LOAD_STEPS = 4                               # static load control: equal steps to W
FREE_ROLLING_STEP = 2e-3                     # the secant's second spin: omega (1 + this)
SEARCH_SLIP_TOLERANCE = 5e-3                 # F_f of the free-rolling search, then continued down
#: the rolling ring: 2.5 deg elements over +/-15 deg round the contact, 30 deg elsewhere - a
#: coarse first ring (ROLLING.md asks for 40-60 nodes along the contact: refine
#: contact_element_angle_rad for converged figures. Measured at 10 psi, 150 lbf, free rolling:
#: the contact nodes span theta -10..+10 deg (X -39.4..+39.4 mm, 9 positions), inside the sector)
ROLL_MESH = {"contact_half_angle_rad": math.radians(15.0),
             "contact_element_angle_rad": math.radians(2.5),
             "coarse_element_angle_rad": math.radians(30.0)}


@dataclasses.dataclass(frozen=True)
class RollingPoint(Record):
    """One steady rolling state: its slips, spin, and the road's forces on the tire (SAE J670
    tire axes, about the contact centre)."""

    slip_angle_deg: float
    sr_loaded: float
    sx_sae: float
    omega_rad_s: float
    fx_N: float
    fy_N: float
    fz_N: float
    mx_Nm: float
    my_Nm: float
    mz_Nm: float
    axle_torque_Nm: float
    sticking_fraction: float          # contact nodes in the stick region (figure 6.12)
    newton_iterations: int
    loose_steps: int = 0              # steps accepted above the tolerance (SolveLog) on its way


@dataclasses.dataclass(frozen=True)
class FreeRolling(Record):
    omega_rad_s: float
    effective_radius_m: float
    loaded_radius_m: float
    torque_Nm: float
    point: RollingPoint


@dataclasses.dataclass(frozen=True, eq=False)
class ContactMap(Record):
    """The footprint of one state (figure 6.12): the nodes in contact (pressure > 0), their
    deformed position in the road plane (SAE tire axes: X forward, Y right), contact pressure
    and whether they stick (:meth:`~workbench.fe.rolling.SteadyRolling.sticking`; none in the
    frictionless static footprint), and the footprint's measure, the static test's
    (:mod:`workbench.tire.footprint`: extent resolved inside the elements, centre pressure over
    a quarter of its half length and half width; hoosier_lc0.md: about the inflation pressure)."""

    label: str                        # "static", "free rolling", "cornering", "drive"
    slip_angle_deg: float
    sx_sae: float
    x_m: np.ndarray
    y_m: np.ndarray
    pressure_Pa: np.ndarray
    sticking: np.ndarray
    footprint: Footprint

    def summary(self) -> dict:
        """Plain values; length and width are twice the footprint's half length and width."""
        f = self.footprint
        return {"label": self.label, "slip_angle_deg": float(self.slip_angle_deg),
                "sx_sae": float(self.sx_sae), "n_nodes": int(len(self.x_m)),
                "length_m": 2 * f.half_length_m, "width_m": 2 * f.half_width_m, "area_m2": f.area_m2,
                "peak_pressure_Pa": float(self.pressure_Pa.max()),
                "centre_pressure_Pa": f.centre_pressure_Pa,
                "sticking_fraction": float(np.mean(self.sticking)),
                "x_m": self.x_m, "y_m": self.y_m, "pressure_Pa": self.pressure_Pa, "sticking": self.sticking}


@dataclasses.dataclass(frozen=True)
class RollingFailure(Record):
    """A sweep point that was not solved: the one whose Newton path failed (its message), and
    those beyond it on the same side, which continuation reaches only through it."""

    slip: str                         # "slip_angle_deg" or the slip ratio's key
    value: float
    message: str


@dataclasses.dataclass(frozen=True)
class RollingResult(Record):
    """Free rolling and the slip sweeps of one pressure, load and speed."""

    pressure_Pa: float
    load_N: float
    speed_m_per_s: float
    mu: float
    mu_source: str
    slip_tolerance: float
    inertia: bool
    free: FreeRolling
    cornering: tuple[RollingPoint, ...]
    drive_brake: tuple[RollingPoint, ...]
    definition: str                   # slip ratio of the drive/brake sweep: "loaded" | "sae"
    n_dofs: int
    time_s: float
    time_split_s: dict[str, float]
    files: tuple[str, ...] = ()
    maps: tuple[ContactMap, ...] = ()  # figure 6.12: static, free rolling, cornering, drive
    failed: tuple[RollingFailure, ...] = ()
    provenance: Provenance = dataclasses.field(default_factory=Provenance)

    def cornering_stiffness_N_per_deg(self) -> float | None:
        d = _slope_at_zero(self.cornering, "slip_angle_deg", "fy_N", SLIP_ANGLE_WINDOW_DEG)
        return None if d is None else -d

    def aligning_stiffness_Nm_per_deg(self) -> float | None:
        return _slope_at_zero(self.cornering, "slip_angle_deg", "mz_Nm", SLIP_ANGLE_WINDOW_DEG)

    def pneumatic_trail_m(self) -> float | None:
        c, a = self.cornering_stiffness_N_per_deg(), self.aligning_stiffness_Nm_per_deg()
        return None if c is None or a is None or c == 0 else a / c

    def longitudinal_stiffness_N(self) -> float | None:
        key = "sr_loaded" if self.definition == "loaded" else "sx_sae"
        d = _slope_at_zero(self.drive_brake, key, "fx_N", SLIP_RATIO_WINDOW)
        return None if d is None else abs(d)

    def summary(self) -> dict:
        """The JSON of ``workbench tire roll`` (issue 12's shape)."""
        def point(p):
            return {k: float(getattr(p, k)) for k in ("slip_angle_deg", "fx_N", "fy_N", "fz_N",
                                                      "mx_Nm", "my_Nm", "mz_Nm", "omega_rad_s",
                                                      "sticking_fraction")} | {
                "slip_ratio": float(p.sr_loaded if self.definition == "loaded" else p.sx_sae),
                "sr_loaded": float(p.sr_loaded), "sx_sae": float(p.sx_sae),
                "newton_iterations": int(p.newton_iterations), "loose_steps": int(p.loose_steps)}
        f = self.free
        sweep = [point(p) for p in self.cornering] + [point(p) for p in self.drive_brake]
        return {"pressure_Pa": float(self.pressure_Pa), "load_N": float(self.load_N),
                "speed_m_per_s": float(self.speed_m_per_s),
                "free_rolling": {"omega_rad_s": f.omega_rad_s, "effective_radius_m": f.effective_radius_m,
                                 "loaded_radius_m": f.loaded_radius_m, "torque_Nm": f.torque_Nm,
                                 "newton_iterations": f.point.newton_iterations},
                "sweep": sweep,
                "cornering_stiffness_N_per_deg": self.cornering_stiffness_N_per_deg(),
                "aligning_stiffness_Nm_per_deg": self.aligning_stiffness_Nm_per_deg(),
                "pneumatic_trail_m": self.pneumatic_trail_m(),
                "longitudinal_stiffness_N": self.longitudinal_stiffness_N(),
                "slip_ratio_definition": self.definition,
                "mu": {"value": float(self.mu), "source": self.mu_source},
                "slip_tolerance_Ff": float(self.slip_tolerance), "inertia": bool(self.inertia),
                "contact_maps": [m.summary() for m in self.maps],
                "failed_points": [f.to_dict() for f in self.failed],
                "n_dofs": int(self.n_dofs), "time_s": float(self.time_s),
                "time_split_s": {k: float(v) for k, v in self.time_split_s.items()}}


def _slope_at_zero(points, slip_key: str, force_key: str, window: float) -> float | None:
    """d(force)/d(slip) at zero slip of the sweep's points (:func:`~workbench.metrics.slip.
    slope_at_zero` over |slip| <= ``window``), per unit of the slip's own unit; None where the
    window holds no point on one side of zero."""
    try:
        return slope_at_zero([getattr(p, slip_key) for p in points], [getattr(p, force_key) for p in points],
                             window)[0]
    except ValueError:
        return None


def slip_values(spec: str, name: str) -> np.ndarray:
    """``start:stop:step`` (inclusive of stop) or a comma list -> values."""
    try:
        if ":" in spec:
            start, stop, step = (float(v) for v in spec.split(":"))
            if step <= 0 or stop < start:
                raise ValueError
            n = int(round((stop - start) / step))
            values = start + step * np.arange(n + 1)
            values[np.abs(values) < 1e-9 * step] = 0.0      # -0.15 + 6 x 0.025 is 2.8e-17
            return values
        return np.array([float(v) for v in spec.split(",")])
    except ValueError:
        raise InputError(f"--{name}: expected start:stop:step (step > 0) or a comma list, got '{spec}'") from None


class _Roller:
    """The inflated, loaded 3D tire and its rolling continuation (module docstring, steps 1-4)."""

    def __init__(self, tire: TireModel, pressure_Pa: float, load_N: float, speed_m_s: float, mu: float,
                 inertia: bool, mesh_overrides: dict | None, slip_tolerance: float, engine: str,
                 note=lambda text: None):
        t0 = time.perf_counter()
        self.V, self.mu, self.Ff, self.W = speed_m_s, mu, slip_tolerance, load_N
        fe = self.fe = build_tire(tire, "3d", mesh_overrides, engine=engine)
        inflated = inflated_path(fe, pressure_Pa, 3)
        system = self.system = PlaneSystem(fe.model, road_contact(fe, inflated.x))
        pressure = pressure_load(fe, system.n_dofs)
        volume = float(fe.mesh.volumes_m3().sum())
        rim = rim_bcs(fe)
        psi = f"{from_si(pressure_Pa, 'psi'):.3g} psi"
        touch = LoadPath(system, rim + [Dirichlet([system.plane_node], 0, INITIAL_CONTACT_M)],
                         extra=pressure.extra(lambda lam: pressure_Pa, fixed_nodes=fe.rim_nodes),
                         n_u=system.n_u + 1, volume_m3=volume)
        touch.x = system.state_of(inflated.x, 0.0)
        advance(touch, 1.0, f"{psi}, initial contact",
                lambda lam: f"plane advance {lam * INITIAL_CONTACT_M * 1e3:.3g} mm")
        W0 = system.contact.force_N(self.u(touch.x), float(touch.x[system.plane_dof]))
        loading = system.load_extra(lambda lam: W0 + lam * (load_N - W0))
        static = LoadPath(system, rim, extra=pressure.extra(lambda lam: pressure_Pa, then=loading,
                                                            fixed_nodes=fe.rim_nodes),
                          n_u=system.n_u + 1, volume_m3=volume)
        static.x = touch.x.copy()
        for lam in np.linspace(1 / LOAD_STEPS, 1, LOAD_STEPS):
            advance(static, lam, f"{psi}, static load", lambda lam: f"load {W0 + lam * (load_N - W0):.4g} N")
        self.static_iterations = len(inflated.log) + len(touch.log) + len(static.log)
        self.static_x = static.x.copy()
        self.t_static = time.perf_counter() - t0
        note(f"static footprint at {load_N:.0f} N: {self.static_iterations} Newton iterations, "
             f"{self.t_static:.0f} s")
        mesh = fe.mesh
        c = system.contact
        self.radius_m = float(np.hypot(mesh.nodes_m[c.nodes, 0], mesh.nodes_m[c.nodes, 2]).max())
        body = fe.model.body
        density = np.array([body.materials[n].density_kg_per_m3 for n in body.mesh.region_names])
        masses = lumped_masses_kg(mesh.nodes_m, mesh.cells, density[body.mesh.cell_region])
        self.rolling = SteadyRolling(mesh.nodes_m, [0.0, 1.0, 0.0], [0.0, 0.0, 0.0], mesh.node_ring,
                                     mesh.theta_rad[mesh.node_position], -1, system.n_dofs,
                                     masses_kg=masses, contact=c, plane_dof=system.plane_dof,
                                     radius_m=self.radius_m, inertia=inertia)
        self.R_L = self.loaded_radius_m(static.x)
        # the ramp's spin: the rule of thumb R_e = R - (R - R_L) / 3 (near free rolling: the
        # friction ramp then meets little slip)
        omega = -self.V / (self.radius_m - (self.radius_m - self.R_L) / 3)
        self._state = lambda w, alpha=0.0, f=slip_tolerance, m=mu: RollingState(  # noqa: E731
            w, road_velocity(self.V, math.radians(alpha)), m, f)
        self.path = RollingPath(system, rim, self.rolling, self._state(omega, m=0.0, f=WIDE_SLIP_TOLERANCE),
                                static.x, other=pressure.extra(lambda lam: pressure_Pa, then=system.load_extra(
                                    lambda lam: load_N)), n_u=system.n_u + 1, volume_m3=volume)
        n = self.path.solve(self._state(omega, f=WIDE_SLIP_TOLERANCE))         # friction ramp
        note(f"friction ramped to mu {mu:g}: {n} Newton iterations")
        self.search_tolerance = max(SEARCH_SLIP_TOLERANCE, slip_tolerance)
        for f in np.geomspace(WIDE_SLIP_TOLERANCE, self.search_tolerance, 3)[1:]:
            n += self.path.solve(self._state(omega, f=float(f)))
            note(f"F_f {f:.3g}: {n} Newton iterations")
        self.ramp_iterations = n
        self._loose_seen = 0              # loose steps of the rolling path already counted

    def u(self, x):
        return self.system.body_state(x)[: self.system.n_u].reshape(-1, 3)

    def loaded_radius_m(self, x) -> float:
        """Axle height over the road plane Z = Z_touch - d (normal -Z, advance d)."""
        c = self.system.contact
        return float(c.point_m[2] - x[self.system.plane_dof])

    def contact_map(self, label: str, x, state, slip_angle_deg: float, sx_sae: float) -> ContactMap:
        """The footprint at the state vector ``x`` (``state`` None: frictionless, no stick)."""
        p, pos, footprint = contact_footprint(self.system.contact, self.fe.mesh.face_sets["tread_surface"],
                                              self.u(x), float(x[self.system.plane_dof]))
        on = p > 0
        stick = self.rolling.sticking(x, state) if state is not None else np.zeros(len(p), bool)
        return ContactMap(label=label, slip_angle_deg=float(slip_angle_deg), sx_sae=float(sx_sae),
                          x_m=pos[on, 0], y_m=pos[on, 1], pressure_Pa=p[on], sticking=stick[on],
                          footprint=footprint)

    def point(self, slip_angle_deg: float, omega: float, R_e: float, iterations: int) -> RollingPoint:
        x, st = self.path.x, self.path.state
        R_L = self.loaded_radius_m(x)
        F, M = self.rolling.resultant(x, st, [0.0, 0.0, R_L])
        on = self.system.contact.pressures_Pa(self.u(x), float(x[self.system.plane_dof])) > 0
        stick = self.rolling.sticking(x, st)
        return RollingPoint(slip_angle_deg=float(slip_angle_deg), sr_loaded=abs(omega) * R_L / self.V - 1,
                            sx_sae=abs(omega) * R_e / self.V - 1, omega_rad_s=float(omega),
                            fx_N=float(F[0]), fy_N=float(F[1]), fz_N=float(F[2]), mx_Nm=float(M[0]),
                            my_Nm=float(M[1]), mz_Nm=float(M[2]),
                            axle_torque_Nm=self.rolling.axle_torque_Nm(x, st),
                            sticking_fraction=float(stick.sum() / max(on.sum(), 1)),
                            newton_iterations=int(iterations), loose_steps=self._loose_since_last())

    def _loose_since_last(self) -> int:
        """Steps of the rolling path accepted above the tolerance since the last point."""
        seen, self._loose_seen = self._loose_seen, len(self.path.path.loose)
        return self._loose_seen - seen


def roll(tire: TireModel, pressure_Pa: float, load_N: float, mu: float, mu_source: str,
         speed_m_s: float = ROAD_SPEED_M_S, slip_angles_deg=(), slip_ratios=(), definition: str = "loaded",
         inertia: bool = True, mesh_overrides: dict | None = None, slip_tolerance: float = SLIP_TOLERANCE,
         engine: str = "kernel", out_dir: str | Path | None = None, progress: bool = True) -> RollingResult:
    """Free rolling, then the cornering sweep ``slip_angles_deg`` and the drive/brake sweep
    ``slip_ratios`` (of ``definition``) at one pressure, load and speed (module docstring)."""
    if definition not in ("loaded", "sae"):
        raise InputError(f"slip ratio definition must be 'loaded' or 'sae', got '{definition}'")
    if not mu > 0:
        raise InputError(f"friction coefficient must be positive, got {mu}")
    if not (pressure_Pa > 0 and load_N > 0 and speed_m_s > 0):
        raise InputError("pressure, load and speed must be positive")
    mesh_overrides = ROLL_MESH if mesh_overrides is None else mesh_overrides
    t0 = time.perf_counter()
    bar = tqdm(desc=f"roll {from_si(pressure_Pa, 'psi'):.3g} psi {from_si(load_N, 'lbf'):.0f} lbf",
               unit=" point", disable=not progress, file=sys.stderr)
    r = _Roller(tire, pressure_Pa, load_N, speed_m_s, mu, inertia, mesh_overrides, slip_tolerance, engine,
                note=bar.set_postfix_str)
    bar.set_postfix_str("loaded, friction ramped")
    t_ramp = time.perf_counter()
    omega = r.path.state.omega_rad_s
    n0 = len(r.path.path.log)
    tolerance_Nm = 1e-4 * load_N * r.radius_m
    # the search at the wider F_f (its secant steps stay inside the friction law's width), then
    # F_f continued down at that spin and the secant refined from there with small steps
    omega0, _, _ = free_rolling(r.path, lambda w: r._state(w, f=r.search_tolerance), omega,
                                omega * (1 + FREE_ROLLING_STEP), torque_tolerance_Nm=tolerance_Nm)
    for f in np.geomspace(r.search_tolerance, slip_tolerance, 3)[1:]:
        r.path.solve(r._state(omega0, f=float(f)))
    omega0, torque0, _ = free_rolling(r.path, lambda w: r._state(w), omega0, omega0 * (1 + 0.05 * FREE_ROLLING_STEP),
                                      torque_tolerance_Nm=tolerance_Nm)
    R_e = speed_m_s / abs(omega0)
    free_point = r.point(0.0, omega0, R_e, len(r.path.path.log) - n0)
    free_index = r.path.last
    free = FreeRolling(omega_rad_s=float(omega0), effective_radius_m=float(R_e),
                       loaded_radius_m=r.loaded_radius_m(r.path.x), torque_Nm=float(torque0), point=free_point)
    bar.update()
    t_free = time.perf_counter()
    states = {"free": r.path.x.copy()}
    failed = []
    maps = [r.contact_map("static", r.static_x, None, 0.0, 0.0),
            r.contact_map("free rolling", r.path.x, r.path.state, 0.0, 0.0)]

    def branch(values, make, label, map_label, zero_is_free=True):
        """Continuation outward from free rolling on each side of zero; a zero slip is the
        free-rolling point itself when ``zero_is_free`` (SA = 0, S_X = 0), else solved (the
        flat-track SR = 0 of eq. 6.4 is omega R_L = V, not free rolling)."""
        out = []
        key = "slip_angle_deg" if label == "SA" else ("sr_loaded" if definition == "loaded" else "sx_sae")
        positive = values > 1e-12 if zero_is_free else values > -1e-12
        for side in (np.sort(values[positive]), np.sort(values[values < 0])[::-1]):
            start, stopped = free_index, None
            for v in side:
                sa, w = make(v)
                if stopped is not None:
                    failed.append(RollingFailure(key, float(v), f"not attempted: the continuation on this "
                                                                f"side stopped at {label} {stopped:+.4g}"))
                    continue
                try:
                    n = r.path.solve(r._state(w, sa), restart_from=start)
                except SolverError as exc:
                    failed.append(RollingFailure(key, float(v), f"rolling at {label} {v:+.4g} (omega {w:.5g} "
                                                                f"rad/s): {exc}"))
                    stopped = float(v)
                    bar.set_postfix_str(f"{label} {v:+.3g}: no convergence")
                    continue
                out.append(r.point(sa, w, R_e, n))
                if v > 1e-12 and not any(m.label == map_label for m in maps):   # the first v > 0
                    maps.append(r.contact_map(map_label, r.path.x, r.path.state, sa, out[-1].sx_sae))
                start = None
                states[f"{label}_{v:+.4g}"] = r.path.x.copy()
                bar.update()
                bar.set_postfix_str(f"{label} {v:+.3g}: Fx {out[-1].fx_N:.0f} N, Fy {out[-1].fy_N:.0f} N")
        zero = [free_point] if zero_is_free and np.any(np.abs(values) < 1e-12) else []
        return tuple(sorted(out + zero, key=lambda p: getattr(p, key)))

    sa = np.asarray(slip_angles_deg, float)
    cornering = branch(sa, lambda v: (float(v), omega0), "SA", "cornering") if sa.size else ()
    t_corner = time.perf_counter()
    sr = np.asarray(slip_ratios, float)
    radius = free.loaded_radius_m if definition == "loaded" else R_e
    drive = branch(sr, lambda v: (0.0, -(1 + float(v)) * speed_m_s / radius), "SR", "drive",
                   zero_is_free=definition == "sae") if sr.size else ()
    t_end = time.perf_counter()
    bar.close()
    result = RollingResult(
        pressure_Pa=float(pressure_Pa), load_N=float(load_N), speed_m_per_s=float(speed_m_s), mu=float(mu),
        mu_source=mu_source, slip_tolerance=float(slip_tolerance), inertia=bool(inertia), free=free,
        cornering=cornering, drive_brake=drive, definition=definition, n_dofs=int(r.system.n_dofs),
        maps=tuple(maps), failed=tuple(failed),
        time_s=t_end - t0,
        time_split_s={"static_s": r.t_static, "friction_ramp_s": t_ramp - t0 - r.t_static,
                      "free_rolling_s": t_free - t_ramp, "cornering_s": t_corner - t_free,
                      "drive_brake_s": t_end - t_corner,
                      **{f"{k}_s_per_iteration": v for k, v in _split(r.path.path).items()}},
        provenance=tire.provenance.merged(Provenance(parameters={
            "pressure_Pa": float(pressure_Pa), "load_N": float(load_N), "speed_m_per_s": float(speed_m_s),
            "mu": float(mu), "mu_source": mu_source, "slip_tolerance": float(slip_tolerance),
            "inertia": bool(inertia), "definition": definition, "engine": engine,
            "mesh_overrides": {k: float(v) for k, v in mesh_overrides.items()}})))
    if out_dir is not None:
        result = dataclasses.replace(result, files=tuple(_write_vtu(r, states, Path(out_dir))))
    return result


def _split(path) -> dict[str, float]:
    """Mean time per Newton iteration of the rolling path: assembly (kernel, contact, friction,
    pressure, line search), factorisation (condensation included) and back-substitution."""
    log = path.log
    n = max(len(log), 1)
    factor = sum(i.factor_s for i in log) / n
    return {"assembly": sum(i.assembly_s for i in log) / n, "factorisation": factor,
            "back_substitution": sum(i.solve_s for i in log) / n - factor}


def _write_vtu(r: _Roller, states: dict, out: Path) -> list[str]:
    """The deformed tire of each point: displacement, contact pressure, slip velocity."""
    mesh = r.fe.mesh
    hexes = HexMesh(mesh.nodes_m, mesh.cells, mesh.cell_region, REGIONS, {})
    c = r.system.contact
    files = []
    for name, x in states.items():
        u = r.u(x)
        p = np.zeros(mesh.n_nodes)
        p[c.nodes] = c.pressures_Pa(u, float(x[r.system.plane_dof]))
        files.append(str(hexes.write_vtu(out / f"roll_{name}.vtu",
                                         point_data={"displacement_m": u, "contact_pressure_Pa": p})))
    return files
