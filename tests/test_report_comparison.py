"""Table 6.4 rendered once (report/comparison.py) for the flat-track and the rolling sections."""

import numpy as np

from workbench.metrics.curves import SlipSweep
from workbench.report.comparison import table_6_4
from workbench.validation.compare import compare, summary_row
from workbench.validation.fe_validation import SweepComparison

SA = np.linspace(-12, 12, 97)


def _curve(force, source="measured"):
    return SlipSweep(test="cornering", pressure_Pa=68948.0, load_N=667.0, ia_deg=0.0, direction="mean",
                     slip_quantity="slip_angle_deg", slip=SA, force_N=force, source=source)


def test_one_table_6_4_for_summary_rows_of_either_kind():
    f = -1500 * np.tanh(SA / 4)
    c = compare(_curve(1.1 * f, "simulated"), _curve(f))
    flat = table_6_4([summary_row(c)], caption="MF against the tests")
    assert "<th>cornering L = 150 lbf</th>" in flat and "stiffness at zero slip, model" in flat
    assert "mean of residual (model - test) [N]" in flat and "apparent mu model / test" in flat
    assert f"{c.peak_mu_model:.3f} / {c.peak_mu_test:.3f}" in flat
    assert "peak |F|" not in flat and "slip range" not in flat and "Mz error" not in flat
    fe = table_6_4([SweepComparison(comparison=c).summary()], caption="FE against the tests", model="FE")
    assert "<th>cornering (slip_angle_deg) L = 150 lbf</th>" in fe
    assert "stiffness FE / test" in fe and "<td>1.1</td>" in fe        # the ratio, 4 significant digits
    assert f"peak |F| FE / test [N]</td><td>{1650 * np.tanh(3):.4g} / {1500 * np.tanh(3):.4g}" in fe
    assert "slip range FE / test (peaks over these)</td><td>-12..12 / -12..12" in fe
