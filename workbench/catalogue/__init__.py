"""The lab-data catalogue: finds datasets in ``lab_data/``, checks their hashes, adds datasets,
scaffolds a new tire. It sits above :mod:`workbench.io` (it parses files with io's readers to
check them) and below the layers that use data (materials, dic, coupon, tire ...).

- :mod:`.datasets`  the catalogue itself: :class:`~.datasets.Dataset` records of
  ``dataset.toml``, the lab-data and model roots, look-up by id, folder or file
  (:func:`~.datasets.resolve_input`), the digest a cache keys on, the tensile sessions of an input
- :mod:`.ingest`  ``workbench datasets add`` (:func:`~.ingest.add_files`, each file parsed before
  it is taken in) and ``check`` (:func:`~.ingest.check_dataset`)
- :mod:`.scaffold`  ``workbench datasets new-tire`` (:func:`~.scaffold.new_tire`, the template's
  values marked ESTIMATE)
"""
