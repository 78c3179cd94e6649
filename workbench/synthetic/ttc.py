"""Synthetic flat-track (TTC format) runs from a known Magic Formula: the truth the tests check.

A run is: a warm-up (road speed ramping up, then slip sweeps while the load ramps, so it is never
steady), then for each condition (pressure x load x inclination) a ramp to the condition, a short
dwell at zero slip and one sweep cycle 0 -> -A -> +A -> 0 of the slip angle (cornering) or the
loaded-radius slip ratio SR (drive/brake). The forces are the Magic Formula's (SAE J670 signs:
FZ < 0, FY opposite to SA) with sweep-direction hysteresis (the up sweep lags by ``hysteresis``
in slip, the down sweep leads) and seeded Gaussian noise. Drive/brake: the machine sets SR =
omega R_L / v - 1; the tire responds to the SAE slip kappa = omega R_e / v - 1 =
(1 + SR) R_e / R_L - 1 with R_L = R0 - Fz / kz and R_e = R0 - Fz / (3 kz) (a simple rolling-radius
model), so Fx(SR = 0) != 0 as in the study's section 6.5.

Files are written as ``.dat`` (tab-delimited) or ``.mat``, in USCS or SI file units, titled
"SYNTHETIC ..." so the reader marks them synthetic.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np
import scipy.io

from ..catalogue.datasets import write_dataset_toml
from ..errors import InputError, NotBuiltError
from ..io.ttc import CHANNELS, REQUIRED
from ..records import Record, write_atomic
from ..units import from_si, parse_quantity
from ..validation.magic_formula import MFParameters, sae_fx, sae_fy, sae_mz

UNIT_SYSTEMS = {
    "USCS": {"ET": "s", "V": "mph", "N": "rpm", "SA": "deg", "IA": "deg", "RL": "in", "RE": "in",
             "P": "psi", "FX": "lb", "FY": "lb", "FZ": "lb", "MX": "ft-lb", "MZ": "ft-lb",
             "NFX": "none", "NFY": "none", "RST": "degF", "TSTI": "degF", "TSTC": "degF",
             "TSTO": "degF", "AMBTMP": "degF", "SR": "none", "SL": "none", "RUN": "none"},
    "SI": {"ET": "s", "V": "kph", "N": "rpm", "SA": "deg", "IA": "deg", "RL": "cm", "RE": "cm",
           "P": "kPa", "FX": "N", "FY": "N", "FZ": "N", "MX": "N-m", "MZ": "N-m", "NFX": "none",
           "NFY": "none", "RST": "degC", "TSTI": "degC", "TSTC": "degC", "TSTO": "degC",
           "AMBTMP": "degC", "SR": "none", "SL": "none", "RUN": "none"},
}
ORDER = REQUIRED + ("SL", "RUN")


def synthetic_tire() -> MFParameters:
    """A made-up MF 6.1 parameter set of FSAE-slick magnitude (mu about 2.5, C_alpha about
    100 lbf/deg at 150 lbf, 10 psi nominal). Synthetic: not the Hoosier LC0's data."""
    coefficients = dict(
        PCX1=1.6, PDX1=2.5, PDX2=-0.12, PEX1=0.1, PEX2=-0.2, PEX4=0.1, PKX1=45.0, PKX2=-2.0,
        PKX3=0.2, PHX1=5e-4, PVX1=0.005, PPX1=-0.3, PPX3=-0.1,
        PCY1=1.45, PDY1=2.55, PDY2=-0.15, PDY3=2.0, PEY1=-0.6, PEY2=-0.3, PEY3=0.05, PEY4=-1.0,
        PKY1=-38.0, PKY2=1.6, PKY3=0.5, PKY4=2.0, PKY6=-1.0, PKY7=0.2, PHY1=0.002, PHY2=0.001,
        PVY1=0.03, PVY2=0.01, PVY3=-0.3, PVY4=-0.2, PPY1=0.4, PPY2=0.8, PPY3=-0.1, PPY4=0.05,
        QBZ1=10.0, QBZ2=-1.0, QBZ9=10.0, QCZ1=1.2, QDZ1=0.08, QDZ2=-0.01, QDZ6=0.002, QDZ8=-0.1,
        QEZ1=-2.0, QEZ4=0.3, QHZ1=0.002, PPZ1=0.5)
    return MFParameters(fittyp=61, fnomin_N=800.0, unloaded_radius_m=0.2286,
                        nompres_Pa=parse_quantity("10 psi", "pressure"),
                        longvl_m_per_s=parse_quantity("25 mph", "velocity"),
                        coefficients=coefficients)


@dataclasses.dataclass(frozen=True)
class SyntheticRunSpec(Record):
    """What to generate. Defaults: the study's test conditions (section 6.2, hoosier_lc0.md)."""

    test: str = "cornering"
    pressures_Pa: tuple[float, ...] = (parse_quantity("10 psi", "pressure"),)
    loads_N: tuple[float, ...] = (parse_quantity("150 lbf", "force"), parse_quantity("200 lbf", "force"))
    ia_deg: tuple[float, ...] = (0.0,)
    slip_angles_deg: tuple[float, ...] = (0.0,)   # drive/brake only; pure slip needs 0
    speed_m_per_s: float = parse_quantity("25 mph", "velocity")
    amplitude: float = 12.0                       # deg (cornering) or SR (drive/brake)
    sweep_rate_per_s: float = 3.0                 # deg/s or SR/s
    hysteresis: float = 0.25                      # slip lag of the up sweep (deg or SR)
    noise_force_N: float = 8.0
    noise_load_N: float = 5.0
    noise_slip: float = 0.02                      # deg or SR
    sample_rate_Hz: float = 50.0
    warmup_s: float = 20.0
    ramp_s: float = 2.0
    dwell_s: float = 2.0
    vertical_stiffness_N_per_m: float = 1.0e5
    seed: int = 0

    @classmethod
    def drive_brake(cls, **kw) -> "SyntheticRunSpec":
        base = dict(test="drive-brake", amplitude=0.15, sweep_rate_per_s=0.04, hysteresis=0.004,
                    noise_slip=2e-4)
        return cls(**{**base, **kw})


@dataclasses.dataclass(frozen=True)
class SyntheticRun(Record):
    """The generated channels (SI, TTC names, SAE J670 file signs) and the truth behind them."""

    spec: SyntheticRunSpec
    tire: MFParameters
    channels: dict[str, np.ndarray]               # TTC channel name -> SI values
    conditions: tuple[dict, ...]                  # pressure_Pa, load_N, ia_deg, slip_angle_deg


def generate_run(spec: SyntheticRunSpec = SyntheticRunSpec(), tire: MFParameters | None = None) -> SyntheticRun:
    """Channels of a synthetic run (see the module docstring)."""
    if spec.test not in ("cornering", "drive-brake"):
        raise InputError(f"kind must be cornering or drive-brake, got '{spec.test}'")
    if spec.test == "drive-brake" and any(sa != 0 for sa in spec.slip_angles_deg):
        raise NotBuiltError("drive/brake at a non-zero slip angle needs combined slip, not built")
    tire = tire or synthetic_tire()
    rng = np.random.default_rng(spec.seed)
    dt = 1.0 / spec.sample_rate_Hz
    conds = [dict(pressure_Pa=p, load_N=l, ia_deg=g, slip_angle_deg=sa)
             for p in spec.pressures_Pa for l in spec.loads_N for g in spec.ia_deg
             for sa in spec.slip_angles_deg]
    seg = {k: [] for k in ("p", "load", "ia", "slip", "v", "dir")}

    def add(n, p, load, ia, slip, v, direction):
        for k, x in zip(seg, (p, load, ia, slip, v, direction)):
            seg[k].append(np.broadcast_to(np.asarray(x, float), (n,)).copy())

    # warm-up: speed ramp, then sweeps while the load ramps (never steady)
    first = conds[0]
    n = int(spec.warmup_s / dt)
    n_speed = max(n // 4, 1)
    tt = np.arange(n) * dt
    add(n_speed, first["pressure_Pa"], first["load_N"] * 0.3, 0.0, 0.0,
        np.linspace(0, spec.speed_m_per_s, n_speed), 0)
    m = n - n_speed
    slip_w = 0.5 * spec.amplitude * np.sin(2 * np.pi * tt[:m] / max(tt[m - 1] / 3, dt))
    add(m, first["pressure_Pa"], np.linspace(0.3, 1.4, m) * max(spec.loads_N), 0.0, slip_w,
        spec.speed_m_per_s, np.sign(np.gradient(slip_w)))
    prev = dict(pressure_Pa=first["pressure_Pa"], load_N=1.4 * max(spec.loads_N), ia_deg=0.0)
    for c in conds:
        nr = int(spec.ramp_s / dt)
        add(nr, np.linspace(prev["pressure_Pa"], c["pressure_Pa"], nr),
            np.linspace(prev["load_N"], c["load_N"], nr), np.linspace(prev["ia_deg"], c["ia_deg"], nr),
            0.0, spec.speed_m_per_s, 0)
        nd = int(spec.dwell_s / dt)
        add(nd, c["pressure_Pa"], c["load_N"], c["ia_deg"], 0.0, spec.speed_m_per_s, 0)
        a = spec.amplitude
        path = np.concatenate([_ramp(0, -a, spec, dt), _ramp(-a, a, spec, dt)[1:], _ramp(a, 0, spec, dt)[1:]])
        add(len(path), c["pressure_Pa"], c["load_N"], c["ia_deg"], path, spec.speed_m_per_s,
            np.sign(np.gradient(path)))
        prev = c
    p, load, ia, slip, v, direction = (np.concatenate(seg[k]) for k in seg)
    n = len(p)
    t = np.arange(n) * dt
    load_meas = load + rng.normal(0, spec.noise_load_N, n)
    r0, kz = tire.unloaded_radius_m, spec.vertical_stiffness_N_per_m
    rl, re = r0 - load / kz, r0 - load / (3 * kz)
    params = tire.values()
    lagged = slip - spec.hysteresis * direction       # up sweep lags, down sweep leads
    if spec.test == "cornering":
        sa_true, sr = lagged, np.zeros(n)
        fy = sae_fy(params, tire.fittyp, load, sa_true, ia, p)
        mz = sae_mz(params, tire.fittyp, load, sa_true, ia, p)
        fx = -0.015 * load                             # rolling resistance
        sa = slip + rng.normal(0, spec.noise_slip, n)
        sr = sr + rng.normal(0, 2e-4, n)
    else:
        sa = np.zeros(n) + rng.normal(0, 0.02, n)
        sr_true = lagged
        kappa = (1 + sr_true) * re / rl - 1
        fx = sae_fx(params, tire.fittyp, load, kappa, ia, p)
        fy = sae_fy(params, tire.fittyp, load, np.zeros(n), ia, p)
        mz = sae_mz(params, tire.fittyp, load, np.zeros(n), ia, p)
        sr = slip + rng.normal(0, spec.noise_slip, n)
    sl = (1 + sr) * re / rl - 1
    omega = v * (1 + sr) / rl
    noise = lambda: rng.normal(0, spec.noise_force_N, n)  # noqa: E731
    fx, fy = fx + noise(), fy + noise()
    mz = mz + rng.normal(0, 0.02 * spec.noise_force_N, n)
    fz = -load_meas
    temp = 300.0 + 30.0 * (1 - np.exp(-t / 60.0))
    channels = {
        "ET": t, "V": v, "N": omega, "SA": sa, "IA": ia, "RL": rl, "RE": re, "P": p, "FX": fx,
        "FY": fy, "FZ": fz, "MX": 0.01 * fy * rl, "MZ": mz, "NFX": fx / load_meas,
        "NFY": fy / load_meas, "RST": np.full(n, 305.0), "TSTI": temp + 2, "TSTC": temp,
        "TSTO": temp - 2, "AMBTMP": np.full(n, 298.0), "SR": sr, "SL": sl, "RUN": np.full(n, 1.0)}
    return SyntheticRun(spec=spec, tire=tire, channels=channels, conditions=tuple(conds))


def _ramp(a, b, spec, dt):
    n = max(int(abs(b - a) / spec.sweep_rate_per_s / dt), 2)
    return np.linspace(a, b, n)


def _file_values(run: SyntheticRun, unit_system: str) -> tuple[dict[str, np.ndarray], dict[str, str]]:
    if unit_system not in UNIT_SYSTEMS:
        raise InputError(f"unit system must be USCS or SI, got '{unit_system}'")
    units = UNIT_SYSTEMS[unit_system]
    out = {}
    for ch in ORDER:
        si = run.channels[ch]
        if CHANNELS[ch][1] == "angle":
            si = np.radians(si)   # channels hold degrees; from_si expects radians
        out[ch] = np.asarray(from_si(si, units[ch]), float)
    return out, {ch: units[ch] for ch in ORDER}


def title_of(run: SyntheticRun, unit_system: str) -> str:
    return (f"SYNTHETIC TTC-format {run.spec.test} run (workbench.synthetic.ttc, seed "
            f"{run.spec.seed}, {unit_system} units): not measured data")


def write_dat(run: SyntheticRun, path: str | Path, unit_system: str = "USCS") -> Path:
    """Tab-delimited: title, channel names, units, data (8 significant digits)."""
    values, units = _file_values(run, unit_system)
    lines = [title_of(run, unit_system), "\t".join(ORDER), "\t".join(units[c] for c in ORDER)]
    data = np.column_stack([values[c] for c in ORDER])
    lines += ["\t".join(f"{x:.8g}" for x in row) for row in data]
    return write_atomic(path, "\n".join(lines) + "\n")


def write_mat(run: SyntheticRun, path: str | Path, unit_system: str = "SI",
              names_layout: str = "channel") -> Path:
    """One vector per channel plus names and units: a ``channel`` struct (TTC layout) or, with
    ``names_layout="arrays"``, top-level ``names``/``units`` cell arrays."""
    values, units = _file_values(run, unit_system)
    mat = {c: values[c].reshape(-1, 1) for c in ORDER}
    names = np.array(list(ORDER), dtype=object)
    unit_list = np.array([units[c] for c in ORDER], dtype=object)
    if names_layout == "channel":
        mat["channel"] = {"name": names, "units": unit_list}
    elif names_layout == "arrays":
        mat["names"], mat["units"] = names, unit_list
    elif names_layout != "none":
        raise InputError(f"names_layout must be channel, arrays or none, got '{names_layout}'")
    mat["testid"] = title_of(run, unit_system)
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp.mat")
    scipy.io.savemat(str(tmp), mat)
    tmp.replace(path)
    return path


def write_flat_track_dataset(folder: str | Path, seed: int = 20261213) -> Path:
    """A study-shaped flat-track dataset (10 psi, 150 and 200 lbf, IA 0, 25 mph; one cornering
    and one drive/brake run, USCS .dat) with its dataset.toml, labelled synthetic."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    specs = {"cornering_run.dat": SyntheticRunSpec(seed=seed),
             "drive_brake_run.dat": SyntheticRunSpec.drive_brake(seed=seed + 1)}
    files = []
    for name, spec in specs.items():
        write_dat(generate_run(spec), folder / name, "USCS")
        files.append({"path": name, "test": spec.test, "seed": spec.seed})
    return write_dataset_toml(folder, {
        "dataset": {"title": "Flat-track cornering and drive/brake runs, TTC .dat format (SYNTHETIC)",
                    "synthetic": True, "format": "ttc", "date": "2026-12-13",
                    "source": ("generated by workbench.synthetic.ttc.write_flat_track_dataset from a "
                               "made-up FSAE-slick Magic Formula 6.1 parameter set (synthetic_tire()), "
                               f"seeds {seed} and {seed + 1}; NOT the Hoosier LC0's measured data, which "
                               "is licensed to TTC members: put real run files here instead")},
        "test": {"machine": "flat track (Calspan TIRF layout)", "speed": "25 mph",
                 "conditions": "P = 10 psi, FZ = 150 and 200 lbf, IA = 0 deg"},
        "files": files})


def main(argv: list[str] | None = None) -> int:
    """``python -m workbench.synthetic.ttc OUTDIR``: write the synthetic flat-track dataset."""
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1:
        print("usage: python -m workbench.synthetic.ttc OUTDIR", file=sys.stderr)
        return 2
    print(write_flat_track_dataset(args[0]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
