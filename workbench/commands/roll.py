"""``workbench tire roll MODEL_DIR``: steady-state rolling of the FE tire (free rolling,
cornering, drive/brake). Its sweeps as SlipSweep records: ``validation.fe_validation.fe_sweeps``."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from ..catalogue.datasets import find_dataset, load_dataset
from ..errors import InputError
from ..records import write_atomic
from ..tire.roll import roll, slip_values
from ..units import parse_quantity
from ..validation.fe_validation import apparent_mu, flat_track_curves
from ..validation.flat_track import analyse_dataset
from . import add_json_flag, emit, table
from .tire_args import add_model_args, cards_text, tire_of_args


def register(tire_actions) -> None:
    """Add ``roll`` to the ``workbench tire`` actions."""
    a = tire_actions.add_parser("roll", help="steady-state rolling: free rolling, cornering and drive/brake sweeps")
    add_model_args(a, engine=True)
    a.add_argument("--pressure", default="10psi", help="inflation pressure with unit")
    a.add_argument("--load", default="150lbf", help="wheel load with unit")
    a.add_argument("--speed", default="25mph", help="road speed with unit")
    a.add_argument("--free", action="store_true", help="free rolling only (also done before every sweep)")
    a.add_argument("--slip-angle", metavar="A:B:STEP", help="cornering sweep in deg, e.g. -12:12:2")
    a.add_argument("--slip-ratio", metavar="A:B:STEP", help="drive/brake sweep, e.g. -0.15:0.15:0.025")
    a.add_argument("--definition", choices=("loaded", "sae"), default="loaded",
                   help="slip ratio: loaded (flat-track SR with R_L, eq. 6.4) or sae (S_X with R_e, eq. 6.3)")
    a.add_argument("--mu", help="tire-road friction coefficient (hoosier_lc0.md: 2.4 to 2.6 from the flat-track data)")
    a.add_argument("--mu-from", metavar="DATASET", help="take mu from a flat-track dataset's apparent peak Fy/Fz")
    a.add_argument("--no-inertia", action="store_true", help="leave out the centrifugal and omega^2 streamline terms")
    a.add_argument("--out", help="folder for the VTU of each point and the result JSON")
    add_json_flag(a)
    a.set_defaults(func=_roll)


def _mu(args, pressure_Pa: float) -> tuple[float, str]:
    if args.mu and args.mu_from:
        raise InputError("give --mu or --mu-from, not both")
    if args.mu_from:
        return _mu_from(args.mu_from, pressure_Pa)
    if not args.mu:
        raise InputError("the friction coefficient is needed: --mu VALUE or --mu-from DATASET "
                         "(the model file has none)")
    try:
        mu = float(args.mu)
    except ValueError:
        raise InputError(f"--mu: expected a number, got '{args.mu}'") from None
    if not mu > 0:
        raise InputError(f"--mu must be positive, got {mu}")
    return mu, "command line (--mu)"


def _mu_from(given: str, pressure_Pa: float) -> tuple[float, str]:
    """mu of a flat-track dataset (a folder with dataset.toml, or a catalogue id): the mean
    apparent peak |F|/Fz of its curves at the inflation pressure, IA 0 (section 4.6), as the
    rolling stage takes it."""
    ds = load_dataset(Path(given) / "dataset.toml") if (Path(given) / "dataset.toml").is_file() \
        else find_dataset(given)
    mu, source = apparent_mu(flat_track_curves(analyse_dataset(ds, fit=False).runs), pressure_Pa)
    return mu, f"dataset {ds.id}{' (synthetic)' if ds.synthetic else ''}: {source}"


def _roll(args) -> int:
    pressure = parse_quantity(args.pressure, "pressure")
    mu, source = _mu(args, pressure)
    sa = slip_values(args.slip_angle, "slip-angle") if args.slip_angle else np.zeros(0)
    sr = slip_values(args.slip_ratio, "slip-ratio") if args.slip_ratio else np.zeros(0)
    if not (args.free or sa.size or sr.size):
        raise InputError("nothing to do: give --free, --slip-angle or --slip-ratio")
    tire = tire_of_args(args)
    r = roll(tire, pressure, parse_quantity(args.load, "force"), mu, source,
             speed_m_s=parse_quantity(args.speed, "velocity"), slip_angles_deg=sa, slip_ratios=sr,
             definition=args.definition, inertia=not args.no_inertia, engine=args.engine, out_dir=args.out)
    summary = dict(r.summary(), cards=tire.card_summary(), files=list(r.files))
    for f in r.failed:                # on stderr whatever the output: the sweep is incomplete
        print(f"workbench: warning: not solved: {f.message}", file=sys.stderr)
    if args.out:
        path = Path(args.out) / "roll.json"
        write_atomic(path, r.to_json())
        summary["files"].append(str(path))

    def text(s):
        f = s["free_rolling"]
        lines = [f"free rolling: omega_0 {f['omega_rad_s']:.3f} rad/s, R_e {f['effective_radius_m'] * 1e3:.2f} mm, "
                 f"R_L {f['loaded_radius_m'] * 1e3:.2f} mm, torque {f['torque_Nm']:.3g} N m "
                 f"({s['n_dofs']} DOFs, {s['time_s']:.0f} s; mu {s['mu']['value']:g} from {s['mu']['source']})"]
        if s["sweep"]:
            rows = [[p["slip_angle_deg"], p["slip_ratio"], p["fx_N"], p["fy_N"], p["fz_N"], p["mz_Nm"],
                     p["newton_iterations"]] for p in s["sweep"]]
            lines.append(table(rows, ["SA deg", "SR", "Fx N", "Fy N", "Fz N", "Mz N m", "Newton"]))
        for key, unit in (("cornering_stiffness_N_per_deg", "N/deg"), ("longitudinal_stiffness_N", "N")):
            if s[key] is not None:
                lines.append(f"{key.replace('_', ' ').rsplit(' ', 1 + (unit == 'N/deg') * 2)[0]}: {s[key]:.4g} {unit}")
        lines += [f"NOT SOLVED: {f['slip']} {f['value']:+.4g}: {f['message']}" for f in s["failed_points"]]
        return "\n".join(lines + ["cards:", cards_text(s["cards"])] + [f"wrote {f}" for f in s["files"]])

    return emit(args, summary, text)

