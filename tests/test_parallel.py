"""workbench.parallel: serial, local processes and a Dask LocalCluster give the same numbers.

The FE case is a coarse TC0D coupon virtual test (1.9 k DOFs, two load steps) at two cord moduli:
the forces from two Dask worker processes must equal the serial ones (same thread budget; to
round-off, 1e-12 relative: measured, a process where numba's OpenMP layer loaded GNU OpenMP
before MKL runs pardiso on MKL's GNU threading and differs from a worker on Intel's by 1.0e-12 N
of 20.94 N; with the same load order the forces are bitwise equal), and rise with the cord
modulus (the cords carry the load along TC0D).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from workbench.errors import InputError
from workbench.parallel import executor

ROOT = Path(__file__).resolve().parent.parent


def scaled_sine(x: float, scale: float) -> float:
    return scale * math.sin(x)


def refuse_negative(x: float) -> float:
    if x < 0:
        raise InputError(f"negative input {x}")
    return x


def budget(_) -> tuple[int, str | None]:
    import os

    import numba

    return numba.get_num_threads(), os.environ.get("OMP_NUM_THREADS")


def coupon_force(cord_modulus_Pa: float) -> np.ndarray:
    from workbench.coupon.model import read_coupon
    from workbench.coupon.virtual import simulate

    model = read_coupon(ROOT / "fe_models" / "coupons" / "tc0d.toml").refined(0.5)
    return simulate(model.with_changes(n_steps=2, max_displacement_m=2e-3), cord_modulus_Pa).force_N


def test_cheap_function_on_a_threaded_local_cluster():
    xs, scales = [0.1 * k for k in range(12)], [2.0] * 12
    expected = [2.0 * math.sin(x) for x in xs]
    with executor("serial") as ex:
        serial = ex.map(scaled_sine, xs, scales)
    with executor("dask", workers=2, processes=False) as ex:
        assert ex.describe() == {"executor": "dask", "workers": 2, "threads_per_worker": 1,
                                 "scheduler": "LocalCluster"}
        dask = ex.map(scaled_sine, xs, scales)
        with pytest.raises(InputError, match="negative input -1"):
            ex.map(refuse_negative, [1.0, -1.0])
    assert serial == dask == expected


def test_local_processes_get_the_thread_budget():
    with executor("local", workers=2, threads_per_worker=2) as ex:
        assert ex.map(budget, range(2)) == [(2, "2"), (2, "2")]
        assert ex.map(scaled_sine, [0.5, 1.5], [1.0, 1.0]) == [math.sin(0.5), math.sin(1.5)]


def test_coupon_virtual_tests_on_dask_workers_equal_serial():
    moduli = [3.0e9, 3.4e9]
    with executor("serial", threads_per_worker=1) as ex:
        serial = ex.map(coupon_force, moduli)
    with executor("dask", workers=2, threads_per_worker=1) as ex:
        assert ex.map(budget, range(2)) == [(1, "1"), (1, "1")]
        dask = ex.map(coupon_force, moduli)
    for s, d in zip(serial, dask):   # bitwise here; 1e-12 N apart where MKL loads another OpenMP
        np.testing.assert_allclose(d, s, rtol=1e-12, atol=0.0)
    assert serial[1][-1] > serial[0][-1] > 0


def test_bad_executor_arguments(monkeypatch):
    import workbench.parallel

    monkeypatch.setattr(workbench.parallel, "SCHEDULER_TIMEOUT_S", 1.0)
    with pytest.raises(InputError, match="expected one of serial, local, dask"):
        executor("mpi")
    with pytest.raises(InputError, match="must be >= 1"):
        executor("serial", threads_per_worker=0)
    with pytest.raises(InputError, match="no Dask scheduler answers"):
        executor(scheduler="tcp://127.0.0.1:9")


def test_sweep_options_choose_the_executor():
    """--serial, a single case or one worker run here; otherwise a Dask cluster (issue 14)."""
    from workbench.parallel import SerialExecutor, SweepOptions

    for options, n in ((SweepOptions(serial=True), 4), (SweepOptions(), 1), (SweepOptions(workers=1), 3)):
        with options.executor(n) as ex:
            assert isinstance(ex, SerialExecutor) and ex.map(pow, [2, 3], [3, 2]) == [8, 9]
    with SweepOptions(workers=2).executor(2) as ex:
        assert ex.kind == "dask" and ex.map(pow, [2, 3], [3, 2]) == [8, 9]


def test_sweep_flags_refuse_bad_workers(capsys):
    from workbench.cli import main

    assert main(["tire", "deflect", "fe_models/hoosier_lc0", "--workers", "0"]) == 2
    assert "--workers must be >= 1" in capsys.readouterr().err
