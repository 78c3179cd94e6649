"""``workbench coupon invert --json`` on the synthetic coupon dataset (heavy: about 12 virtual
tests on a coarse mesh; the JSON shape of the issue, not the accuracy, which
tests/test_coupon_inverse.py checks)."""

import json

import pytest

from workbench.cli import main

pytestmark = pytest.mark.heavy


def test_invert_json_shape(capsys):
    assert main(["coupon", "invert", "--refine", "0.3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    E = out["cord_modulus_Pa"]
    assert 1e9 < E["value"] < 1e10 and 0 < E["stderr"] < E["value"]
    assert E["between_curve_stderr"] > 0
    assert out["objective"] > 0 and out["synthetic"] is True
    tc45 = out["predictions"]["TC45D"]
    planar = out["predictions"]["planar"]
    assert len(tc45["displacement_m"]) == len(tc45["force_N"]) == 9
    assert len(planar["displacement_m"]) == len(planar["force_N"]) == 6
    assert planar["displacement_m"][-1] == pytest.approx(2.5e-3)
    assert {f["coupon"] for f in out["curve_fits"]} == {"TC0D", "TC90D"}
