"""Uncertainty and sensitivity: declared uncertain inputs, Morris screening, Sobol indices and
Latin-hypercube bands (:mod:`.sensitivity`, model-independent), and the tire-level study that
perturbs a tire model by its declared estimates and measured spreads (:mod:`.tire`)."""
