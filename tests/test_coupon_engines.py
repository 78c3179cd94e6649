"""``coupon simulate --engine kernel|sfepy``: the same coupon through our compiled kernel and
through SfePy's own terms (the reference engine) gives the same grip forces and sensor strains
to round-off, from the CLI (issue 10). A coarse TC90D (refine 0.4) keeps it fast."""

import json

import numpy as np
import pytest

from workbench.cli import main


def _simulate(capsys, engine):
    assert main(["coupon", "simulate", "fe_models/coupons/tc90d.toml", "--refine", "0.4",
                 "--engine", engine, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_kernel_and_sfepy_engines_agree_from_the_cli(capsys):
    kernel, sfepy = _simulate(capsys, "kernel"), _simulate(capsys, "sfepy")
    assert (kernel["engine"], sfepy["engine"]) == ("kernel", "sfepy")
    assert kernel["n_dofs"] == sfepy["n_dofs"]
    f_k, f_s = np.array(kernel["force_N"]), np.array(sfepy["force_N"])
    assert f_k[-1] > 1.0                       # the coupon carried load
    np.testing.assert_allclose(f_s, f_k, rtol=1e-6, atol=1e-9 * f_k[-1])
    for name, strain in kernel["sensor_strain"].items():
        np.testing.assert_allclose(sfepy["sensor_strain"][name], strain, rtol=1e-6, atol=1e-12)


def test_unknown_engine_is_refused(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["coupon", "simulate", "fe_models/coupons/tc90d.toml", "--engine", "abaqus"])
    assert exc.value.code == 2
    assert "abaqus" in capsys.readouterr().err
