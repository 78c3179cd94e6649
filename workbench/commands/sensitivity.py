"""``workbench tire sensitivity MODEL_DIR --output spring_rate --pressure 10psi``: Morris
screening of a tire prediction over every declared uncertain input (``uncertainty.toml`` beside
``tire.toml``: the estimates' ranges; the cord modulus and rubber spreads from their fits),
its Latin-hypercube 90 % band and, on request, Sobol indices of the top inputs. Each FE run is
a full virtual load-deflection test (about 2 minutes at 10 psi on the sweep mesh on 2 cores):
r (k + 1) + 1 + n runs, k inputs, r trajectories, n band runs.

``workbench tire crown-study MODEL_DIR --pressure 10psi``: the generated crown against the slick
alternative (``workbench.uncertainty.crown``): two load-deflection tests side by side."""

from __future__ import annotations

from ..errors import InputError
from ..tire.deflect import SWEEP_MESH
from ..tire.model import read_tire_model
from ..uncertainty.crown import crown_study
from ..uncertainty.tire import (COARSE_MESH, OUTPUTS, SectionBuilds, estimate_inputs, measured_inputs,
                                tire_sensitivity, with_crown)
from ..units import from_si, parse_quantity
from . import add_json_flag, add_sweep_flags, emit, sweep_options, table


def add_parser(s) -> None:
    a = s.add_parser("sensitivity", help="Morris ranking and 90 % band of a prediction over "
                                         "the declared uncertain inputs (uncertainty.toml)")
    a.add_argument("model", help="model folder with tire.toml and uncertainty.toml")
    a.add_argument("--output", choices=tuple(OUTPUTS), default="spring_rate",
                   help="the prediction (spring_rate: over 50 lbf to --load, N/m)")
    a.add_argument("--pressure", default="10psi", help="inflation pressure with unit")
    a.add_argument("--load", default="250lbf", help="maximum wheel load with unit")
    a.add_argument("--trajectories", type=int, default=4, help="Morris trajectories r")
    a.add_argument("--band-runs", type=int, default=32, help="Latin-hypercube runs of the band")
    a.add_argument("--sobol-top", type=int, default=0,
                   help="Sobol indices of this many top inputs (0: none; base x (m + 2) runs)")
    a.add_argument("--sobol-base", type=int, default=8, help="Sobol base samples (power of 2)")
    a.add_argument("--seed", type=int, default=0, help="seed of the designs")
    a.add_argument("--mesh", choices=("sweep", "full", "coarse"), default="sweep",
                   help="sweep: the tire deflect sweep mesh (default); full: tire.toml [mesh]; "
                        "coarse: to check the plumbing with real FE runs, not for results")
    a.add_argument("--estimates-only", action="store_true",
                   help="leave out the measured inputs (no coupon and rubber fits)")
    a.add_argument("--constraint", choices=("section", "none"), default="section",
                   help="joint constraint of the inputs, by rejection: section (default: the "
                        "perturbed tire's section mesh must build, about 1 s a point) or none")
    a.add_argument("--crown", choices=("generated", "slick"),
                   help="the crown shape to study (default: tire.toml's [profile] crown); "
                        "uncertainty.toml entries with another crown are left out")
    add_sweep_flags(a)
    add_json_flag(a)
    a.set_defaults(func=_sensitivity)

    a = s.add_parser("crown-study", help="generated against slick crown: load-deflection shape, "
                                         "footprint width, centre / shoulder pressure, air share")
    a.add_argument("model", help="model folder with tire.toml")
    a.add_argument("--pressure", default="10psi", help="inflation pressure with unit")
    a.add_argument("--load", default="250lbf",
                   help="the spring rate's range ends here (table 5.2: 50 lbf to this load)")
    a.add_argument("--path-to", default="400lbf",
                   help="the load paths end here (past --load: the fig. 5.5 linear-region test "
                        "needs six points)")
    a.add_argument("--mesh", choices=("sweep", "full"), default="sweep",
                   help="sweep: the tire deflect sweep mesh (default); full: tire.toml [mesh]")
    add_sweep_flags(a)
    add_json_flag(a)
    a.set_defaults(func=_crown_study)


def _crown_study(args) -> int:
    options = sweep_options(args)
    tire = read_tire_model(args.model)
    with options.executor(n_cases=2) as ex:
        study = crown_study(tire, parse_quantity(args.pressure, "pressure"),
                            parse_quantity(args.load, "force"),
                            SWEEP_MESH if args.mesh == "sweep" else None, executor=ex,
                            path_to_N=parse_quantity(args.path_to, "force"))

    def text(out):
        lines = [f"crown study at {from_si(out['pressure_Pa'], 'psi'):.3g} psi: the spring rate over "
                 f"{round(from_si(out['spring_rate_range_N'][0], 'lbf'), -1):.0f}-"
                 f"{round(from_si(out['spring_rate_range_N'][1], 'lbf'), -1):.0f} lbf changes by "
                 f"{out['spring_rate_change'] * 100:+.1f} % from the generated to the slick crown "
                 f"({out['wall_s']:.0f} s)"]
        for c in out["cases"]:
            linear = ("no linear region (fig. 5.5 test)" if c["linear_region_N"] is None else
                      f"linear {from_si(c['linear_region_N'][0], 'lbf'):.0f}-"
                      f"{from_si(c['linear_region_N'][1], 'lbf'):.0f} lbf, "
                      f"{c['linear_rate_N_per_m'] / 1e3:.1f} N/mm")
            lines.append(f"\n{c['crown']}: tread drop {c['tread_drop_m'] * 1e3:.1f} mm, mass "
                         f"{c['mass_kg']:.2f} kg, spring rate {c['spring_rate_N_per_m'] / 1e3:.1f} "
                         f"N/mm; {linear}")
            lines.append(table([[from_si(W, 'lbf'), d * 1e3, k / 1e3 if k is not None else "-", b * 1e3,
                                 a * 1e3, pc / 1e3 if pc is not None else "-",
                                 ps / 1e3 if ps is not None else "-", air]
                                for W, d, k, b, a, pc, ps, air in zip(
                                    c["load_N"], c["deflection_m"],
                                    [None] + c["interval_slopes_N_per_m"], c["half_width_m"],
                                    c["half_length_m"], c["centre_pressure_Pa"],
                                    c["shoulder_pressure_Pa"], c["air_share"])],
                               ["load lbf", "defl mm", "slope N/mm", "half width mm",
                                "half length mm", "centre kPa", "shoulder kPa", "air share"]))
        return "\n".join(lines)

    return emit(args, study.summary(), text)


def _sensitivity(args) -> int:
    if min(args.trajectories, args.band_runs) < 1:
        raise InputError("--trajectories and --band-runs must be at least 1")
    options = sweep_options(args)
    tire = read_tire_model(args.model)
    if args.crown:
        tire = with_crown(tire, args.crown)
    inputs = estimate_inputs(tire)
    factor = None
    if not args.estimates_only:
        measured, factor, _ = measured_inputs(args.model, progress=True)
        inputs += measured
    unit, evaluator = OUTPUTS[args.output]
    mesh = {"sweep": SWEEP_MESH, "coarse": COARSE_MESH}.get(args.mesh)
    fn = evaluator(tire, parse_quantity(args.pressure, "pressure"),
                   parse_quantity(args.load, "force"), mesh_overrides=mesh, rubber_factor=factor)
    with options.executor(n_cases=args.band_runs) as ex:
        result = tire_sensitivity(fn, inputs, args.output, unit, trajectories=args.trajectories,
                                  band_runs=args.band_runs, sobol_top=args.sobol_top,
                                  sobol_base=args.sobol_base, seed=args.seed, executor=ex,
                                  feasible=SectionBuilds(tire, mesh, factor)
                                  if args.constraint == "section" else None)
    out = result.summary()

    def text(r):
        b = r["band"]
        head = (f"{r['output']} ({r['unit']}): nominal {r['nominal']:.5g}, 90 % band "
                f"{b['p05']:.5g} - {b['p95']:.5g} (median {b['p50']:.5g}, {b['runs']} runs); "
                f"{r['runs']} FE runs, {r['wall_s']:.0f} s; outside the joint constraint (the "
                f"section must build): {r['rejected_trajectories']} Morris trajectories and "
                f"{b['rejected']} band points drawn and left out")
        return head + "\n" + table([[x["input"], x["mu_star"], x["sigma"], x["S1"], x["ST"],
                                     x["source"][:60]] for x in r["ranking"]],
                                   ["input", "mu_star", "sigma", "S1", "ST", "source"])

    return emit(args, out, text)
