"""The study's measures of curves, each defined once, for virtual tests and validation alike.

* :mod:`.curves` - :class:`~.curves.SlipSweep`, a force against slip curve (measured, synthetic
  or simulated) with its condition;
* :mod:`.slip` - eq. (6.1) area error, residuals, the slope at zero slip (cornering,
  longitudinal and aligning stiffness), peak mu, pull forces (sections 6.4-6.6);
* :mod:`.spring_rate` - the spring rate over the linear region of a load-deflection curve
  (section 5.2.1, figure 5.5);
* :mod:`.vertical` - the unloaded radius and vertical stiffness of the line R_L = R0 - Fz / k_z
  (the test's RL channel and the FE tire's free-rolling loaded radii alike).

A measure a virtual test needs lives here, below the test (``workbench.tire``); comparing a
model with a test is :mod:`workbench.validation`'s.
"""
