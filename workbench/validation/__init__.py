"""Validation: model against test, the Magic Formula, its fit and ``.tir``.

Flow: :func:`workbench.io.ttc.read_ttc` -> :func:`segment.segment_run` -> :func:`segment.all_curves`
(:class:`~workbench.metrics.curves.SlipSweep` records, also what simulations produce) ->
:func:`compare.compare` (table 6.4, on the measures of :mod:`workbench.metrics`) ->
:func:`mf_fit.fit_magic_formula` -> :func:`tir_writer.write_tir`; :func:`flat_track.analyse_files` /
:func:`flat_track.analyse_dataset` run that chain for the CLI and the report section
(:func:`workbench.report.ttc.ttc_section`); :mod:`fe_validation` compares the FE tire's rolling
sweeps with the flat-track tests.
"""
