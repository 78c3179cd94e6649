"""2D digital image correlation: speckle images -> displacement and strain fields, vs FE.

- :mod:`.subsets`  options, subset grid, status codes; :class:`~.subsets.Correlation` per grid point
- :mod:`.icgn`  batched IC-GN (ZNSSD, first-order shapes) on a set of subsets
- :mod:`.correlate`  an image pair: ZNCC seeds, guided propagation, each front refined by IC-GN
- :mod:`.interpolation`  bicubic B-spline grey levels and exact gradients
- :mod:`.strain`  plane-fit gradients; Green-Lagrange, engineering, log strain; principals
- :mod:`.analysis`  image pair -> :class:`~workbench.io.dicexport.DICField`
- :mod:`.sequence`  total or incremental reference over an image sequence
- :mod:`.compare`  FE surface field on the DIC points, difference maps, sensor points
- :mod:`.plot`  contour overlays (PNG)
- :mod:`.speckle`  synthetic speckle with a known motion, free of interpolation bias
- :mod:`.images`  reading images and masks
"""
