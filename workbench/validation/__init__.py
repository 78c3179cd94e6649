"""Validation: flat-track curves, the study's metrics, the Magic Formula, its fit and ``.tir``.

Flow: :func:`workbench.io.ttc.read_ttc` -> :func:`segment.segment_run` -> :func:`segment.all_curves`
(:class:`curves.SlipSweep` records, also what simulations produce) -> :mod:`metrics` and
:func:`compare.compare` (table 6.4) -> :func:`mf_fit.fit_magic_formula` -> :func:`tir.write_tir`;
:func:`flat_track.analyse_files` / :func:`flat_track.analyse_dataset` run that chain for the CLI
and the report section (:func:`workbench.report.ttc.ttc_section`).
Modules are imported where used (``from workbench.validation.segment import segment_run``).
"""
