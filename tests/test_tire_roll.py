"""Steady-state rolling of the FE tire (workbench.tire.roll, ``workbench tire roll``).

Fast: the sweep parsing, the stiffnesses of a result from its points (table 6.4's slope at zero
slip of known curves), the SlipSweep records of a result, the CLI's one-line errors. Heavy: the
Hoosier at 10 psi, 150 lbf, 25 mph on the coarse rolling ring - free rolling, the cornering
stiffness inside hoosier_lc0.md's band, Fy odd about its ply-steer offset.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from workbench.cli import main
from workbench.errors import InputError
from workbench.tire.roll import FreeRolling, RollingPoint, RollingResult, slip_values

MODEL = str(Path(__file__).resolve().parents[1] / "fe_models" / "hoosier_lc0")


def test_slip_values_parse_ranges_and_lists():
    np.testing.assert_allclose(slip_values("-12:12:2", "slip-angle"), np.arange(-12, 13, 2))
    np.testing.assert_allclose(slip_values("-0.15:0.15:0.025", "slip-ratio"),
                               np.linspace(-0.15, 0.15, 13), atol=1e-15)
    assert slip_values("-0.15:0.15:0.025", "slip-ratio")[6] == 0.0     # exactly: free rolling
    np.testing.assert_allclose(slip_values("1,-2.5", "slip-angle"), [1, -2.5])
    for bad in ("1:0:1", "0:1:0", "a:b:c", "x"):
        with pytest.raises(InputError, match="--slip-angle"):
            slip_values(bad, "slip-angle")


def _point(sa=0.0, sr=0.0, fx=0.0, fy=0.0, mz=0.0):
    return RollingPoint(slip_angle_deg=sa, sr_loaded=sr, sx_sae=sr * 0.99, omega_rad_s=-50.0 * (1 + sr), fx_N=fx,
                        fy_N=fy, fz_N=-667.0, mx_Nm=0.0, my_Nm=0.0, mz_Nm=mz, axle_torque_Nm=0.0,
                        sticking_fraction=0.5, newton_iterations=3)


def _result():
    """Linear curves: Fy = -300 N/deg SA, Mz = 6 N m/deg SA, Fx = 9000 N SR (plus curvature
    that the slope at zero cancels: the cubic over the five slip angles within 2 deg, the
    straight line through the two slip ratios within 0.03, their central difference)."""
    free = _point()
    sa = np.array([-2.0, -1.0, 1.0, 2.0])
    cornering = tuple(_point(sa=a, fy=-300 * a + 5 * a ** 2, mz=6 * a - 0.1 * a ** 2) for a in sa) + (free,)
    sr = np.array([-0.05, -0.025, 0.025, 0.05])
    drive = tuple(_point(sr=s, fx=9000 * s - 2e4 * s ** 2) for s in sr)
    return RollingResult(pressure_Pa=68947.6, load_N=667.2, speed_m_per_s=11.176, mu=2.5, mu_source="test",
                         slip_tolerance=5e-4, inertia=True,
                         free=FreeRolling(omega_rad_s=-50.0, effective_radius_m=0.2235,
                                          loaded_radius_m=0.215, torque_Nm=1e-3, point=free),
                         cornering=tuple(sorted(cornering, key=lambda p: p.slip_angle_deg)),
                         drive_brake=drive, definition="loaded", n_dofs=100, time_s=1.0, time_split_s={})


def test_stiffnesses_are_the_slopes_at_zero_slip_of_table_6_4():
    r = _result()
    assert r.cornering_stiffness_N_per_deg() == pytest.approx(300.0, rel=1e-12)
    assert r.aligning_stiffness_Nm_per_deg() == pytest.approx(6.0, rel=1e-12)
    assert r.pneumatic_trail_m() == pytest.approx(6.0 / 300.0, rel=1e-12)
    assert r.longitudinal_stiffness_N() == pytest.approx(9000.0, rel=1e-12)
    s = r.summary()
    assert {"free_rolling", "sweep", "cornering_stiffness_N_per_deg", "longitudinal_stiffness_N", "mu"} <= set(s)
    assert s["mu"] == {"value": 2.5, "source": "test"}
    assert set(s["free_rolling"]) >= {"omega_rad_s", "effective_radius_m", "loaded_radius_m", "torque_Nm"}
    assert all("newton_iterations" in p and "slip_ratio" in p for p in s["sweep"])
    assert len(s["sweep"]) == 9


def test_result_as_simulated_steady_slip_sweeps():
    from workbench.validation.fe_validation import fe_sweeps

    corner, drive, _ = fe_sweeps(_result())
    assert (corner.test, corner.direction, corner.source, corner.slip_quantity) == \
        ("cornering", "steady", "simulated", "slip_angle_deg")
    np.testing.assert_allclose(corner.slip, [-2, -1, 0, 1, 2])
    assert corner.force_N[0] > 0 > corner.force_N[-1]         # SAE: Fy opposes the slip angle
    assert drive.slip_quantity == "sr_loaded" and drive.force_N[-1] > 0


@pytest.mark.parametrize("argv, message", [
    ([], "friction coefficient is needed"),
    (["--mu", "2.5"], "nothing to do"),
    (["--mu", "-1", "--free"], "--mu must be positive"),
    (["--mu", "2.5", "--mu-from", "x", "--free"], "not both"),
    (["--mu", "2.5", "--slip-angle", "3:1:1"], "--slip-angle"),
])
def test_cli_refuses_bad_options_in_one_line(argv, message, capsys):
    assert main(["tire", "roll", MODEL, *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_mu_from_a_flat_track_dataset_is_its_apparent_peak_with_the_source():
    """--mu-from takes the rolling stage's mu: the mean apparent peak |F|/Fz at the pressure,
    by folder or by catalogue id, named with its dataset and the synthetic label."""
    from workbench.catalogue.datasets import find_dataset
    from workbench.commands.roll import _mu_from
    from workbench.validation.fe_validation import apparent_mu, flat_track_curves
    from workbench.validation.flat_track import analyse_dataset

    p = 10 * 6894.757
    ds = find_dataset("hoosier_lc0/flat_track")
    expected, _ = apparent_mu(flat_track_curves(analyse_dataset(ds, fit=False).runs), p)
    by_id = _mu_from("hoosier_lc0/flat_track", p)
    by_folder = _mu_from(str(ds.root), p)
    assert by_id[0] == by_folder[0] == pytest.approx(expected) and 1.5 < expected < 3.5
    assert "hoosier_lc0/flat_track (synthetic)" in by_id[1] and "apparent peak" in by_id[1]
    with pytest.raises(InputError, match="no flat-track curve"):
        _mu_from("hoosier_lc0/flat_track", 30 * 6894.757)


@pytest.mark.heavy
def test_hoosier_free_rolling_and_cornering(capsys):
    """10 psi, 150 lbf, 25 mph, mu 2.5, the coarse rolling ring (measured 2026-12-18: omega_0
    -49.55 rad/s, R_e 225.6 mm = 8.88 in, R_L 219.7 mm, cornering stiffness 557 N/deg = 125
    lbf/deg, trail 24.5 mm, ply steer Fy(0) = -24 N; 12 min on the loaded machine, 150 s with
    the growing pattern and the load predictor): zero axle
    torque, R_L < R_e < R, the cornering stiffness inside hoosier_lc0.md's 60-200 lbf/deg, Fy
    opposing the slip angle and its part odd about the ply-steer offset within 3 %."""
    assert main(["tire", "roll", MODEL, "--mu", "2.5", "--slip-angle", "-1,0,1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    f = out["free_rolling"]
    assert f["loaded_radius_m"] < f["effective_radius_m"] < 9.2 * 0.0254
    assert abs(f["torque_Nm"]) < 1e-4 * 667.2 * 0.23
    assert 60 * 4.448 < out["cornering_stiffness_N_per_deg"] < 200 * 4.448
    by_sa = {p["slip_angle_deg"]: p for p in out["sweep"]}
    fy0 = by_sa[0.0]["fy_N"]
    assert by_sa[1.0]["fy_N"] < 0 < by_sa[-1.0]["fy_N"]
    assert by_sa[1.0]["fy_N"] - fy0 == pytest.approx(-(by_sa[-1.0]["fy_N"] - fy0), rel=0.03)
    assert out["mu"]["source"] == "command line (--mu)"


def _map(label, p_centre=69e3, p_edge=150e3, sa=0.0, n=21):
    """A rectangular footprint 80 x 120 mm whose pressure rises from p_centre at the centre
    to p_edge at the shoulders (|y| = 60 mm), measured as the static test measures it."""
    from workbench.tire.footprint import measure_footprint
    from workbench.tire.roll import ContactMap

    x, y = np.meshgrid(np.linspace(-0.04, 0.04, n), np.linspace(-0.06, 0.06, n))
    p = p_centre + (p_edge - p_centre) * (y / 0.06) ** 2
    node = np.arange(n * n).reshape(n, n)
    faces = np.stack([node[:-1, :-1], node[:-1, 1:], node[1:, 1:], node[1:, :-1]], axis=-1).reshape(-1, 4)
    pos = np.column_stack([x.ravel(), y.ravel(), np.zeros(n * n)])
    footprint = measure_footprint(p.ravel(), pos, np.full(n * n, 1e-4), faces)
    return ContactMap(label=label, slip_angle_deg=sa, sx_sae=0.0, x_m=x.ravel(), y_m=y.ravel(),
                      pressure_Pa=p.ravel(), sticking=(x.ravel() > 0), footprint=footprint)


def test_contact_map_summary_is_its_footprint_and_round_trips_json():
    """The summary's length, width, area and centre pressure are the static test's footprint
    (workbench.tire.footprint): here the whole 80 x 120 mm rectangle in contact, the centre
    pressure the mean over |x| <= 10 mm, |y| <= 15 mm (the rows at 0, +/-6, +/-12 mm)."""
    from workbench.tire.roll import ContactMap

    m = _map("static")
    y = np.linspace(-0.06, 0.06, 21)
    expected = 69e3 + 81e3 * np.mean((y[np.abs(y) <= 0.015] / 0.06) ** 2)
    s = m.summary()
    assert s["centre_pressure_Pa"] == pytest.approx(expected, rel=1e-12)
    # the outermost sample points lie half a sample (1/32 of a face) inside the rectangle
    assert s["length_m"] == pytest.approx(0.08 * 319 / 320) and s["width_m"] == pytest.approx(0.12 * 319 / 320)
    assert s["area_m2"] == pytest.approx(0.08 * 0.12, rel=1e-12)
    assert s["peak_pressure_Pa"] == pytest.approx(150e3) and 0.4 < s["sticking_fraction"] < 0.6
    back = ContactMap.from_json(m.to_json())
    np.testing.assert_array_equal(back.pressure_Pa, m.pressure_Pa)
    assert np.array_equal(back.sticking.astype(bool), m.sticking) and back.footprint == m.footprint


def test_contact_map_figure_draws_every_map_of_every_load(tmp_path):
    import json as _json

    from workbench.records import to_plain
    from workbench.report.rolling import contact_map_figure

    maps = [_map("static").summary(), _map("free rolling").summary(), _map("cornering", sa=2.0).summary()]
    rolling = [{"load_N": 667.2, "contact_maps": _json.loads(_json.dumps(to_plain(maps)))},
               {"load_N": 889.6, "contact_maps": _json.loads(_json.dumps(to_plain(maps[:2])))}]
    fig = contact_map_figure(rolling, tmp_path)
    assert fig is not None and (tmp_path / fig.path).stat().st_size > 10_000
    assert "figure 6.12" in fig.caption
    assert contact_map_figure([{"load_N": 1.0, "contact_maps": []}], tmp_path) is None


class _FakeRoller:
    """The _Roller interface roll() uses, on a scalar 'state': free rolling at omega = -50
    (torque linear in omega), every slip point solved unless |SA| >= 6 deg or S_X <= -0.1."""

    def __init__(self, *args, note=None, **kw):
        import types

        from workbench.fe.rolling import RollingState

        self.t_static, self.radius_m, self.search_tolerance, self.static_x = 1.0, 0.23, 5e-3, np.zeros(2)
        self.system = types.SimpleNamespace(n_dofs=2)
        self._state = lambda w, alpha=0.0, f=5e-4, m=2.5: RollingState(w, (-11.176, alpha, 0.0), m, f)
        roller = self

        class Path:
            def __init__(self):
                self.path = types.SimpleNamespace(log=[])
                self.state, self.last, self.x = self._st(-49.0), 0, np.zeros(2)
                self.rolling = types.SimpleNamespace(axle_torque_Nm=lambda x, st: 100.0 * (st.omega_rad_s + 50.0))

            _st = staticmethod(lambda w: roller._state(w))

            def solve(self, state, restart_from=None):
                from workbench.errors import SolverError

                alpha = state.road_velocity_m_s[1]
                sx = abs(state.omega_rad_s) * 11.176 / 50.0 / 11.176 - 1
                if abs(alpha) >= 6 or sx <= -0.1 + 1e-9:
                    raise SolverError("Newton did not converge (fake)")
                self.state, self.last = state, self.last + 1
                self.path.log.append(types.SimpleNamespace(assembly_s=0.0, solve_s=0.0, factor_s=0.0))
                return 1

        self.path = Path()

    def loaded_radius_m(self, x):
        return 0.22

    def point(self, sa, omega, R_e, n):
        return _point(sa=sa, sr=abs(omega) * R_e / 11.176 - 1, fy=-300.0 * sa, mz=5.0 * sa)

    def contact_map(self, label, x, state, sa, sx):
        return _map(label, sa=sa)


def test_a_point_that_fails_is_listed_with_those_beyond_it_and_the_sweep_goes_on(monkeypatch):
    import types

    import workbench.tire.roll as roll_module
    from workbench.records import Provenance

    monkeypatch.setattr(roll_module, "_Roller", _FakeRoller)
    r = roll_module.roll(types.SimpleNamespace(provenance=Provenance()), 68947.6, 667.2, 2.5, "test", slip_angles_deg=[-8, -6, -4, 0, 4, 6, 8],
                         slip_ratios=[-0.15, -0.1, -0.05, 0.0, 0.05], definition="sae", progress=False)
    assert [p.slip_angle_deg for p in r.cornering] == [-4, 0, 4]
    failed = {(f.slip, f.value): f.message for f in r.failed}
    assert set(failed) == {("slip_angle_deg", v) for v in (-8, -6, 6, 8)} | {("sx_sae", -0.15), ("sx_sae", -0.1)}
    assert "fake" in failed[("slip_angle_deg", 6)] and "SA +6" in failed[("slip_angle_deg", 6)]
    assert failed[("slip_angle_deg", 8)].startswith("not attempted") and "SA +6" in failed[("slip_angle_deg", 8)]
    assert len(r.drive_brake) == 3 and r.summary()["failed_points"][0]["message"]
