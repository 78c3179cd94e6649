"""The tire: its model folder read into records, the FE tire built from them, virtual tests.

    tire.toml --read_tire_model--> TireModel --build_tire--> TireFE --> inflate / deflect / roll
                                   (section, mesh spec,                 (InflationResult,
                                    cards + origins)                     LoadDeflectionResult, ...)

* :mod:`~workbench.tire.samples` - profile sample points of a cut section and their CSV file;
* :mod:`~workbench.tire.lagrange` - the Lagrange-piece profile curves and their fit (eqs 4.1-4.2);
* :mod:`~workbench.tire.phb` - the PHB contour (eqs 5.1-5.2) and the bias cord angle law;
* :mod:`~workbench.tire.generated` - the generated profile of a tire without a measured section;
* :mod:`~workbench.tire.photo` - sample points from a photo of a cut section;
* :mod:`~workbench.tire.section` - the cross-section: bands, segments, regions, rebar layers;
* :mod:`~workbench.tire.mesh` - the section mesh, the axisymmetric wedge, the revolved 3D ring;
* :mod:`~workbench.tire.dimensions` - the nominal dimensions ([DIMENSION] of a .tir);
* :mod:`~workbench.tire.model` - the :class:`~workbench.tire.model.TireModel` record (tire.toml
  read once; every region's card and its origin: model file, pinned, or fitted from a dataset)
  and the FE builder (rim, wedge ties, follower pressure, road contact, the inflated state);
* :mod:`~workbench.tire.mass` - the mass check against the weighed tire (table 4.5);
* :mod:`~workbench.tire.inflate` - inflation against PHB theory (section 5.1);
* :mod:`~workbench.tire.footprint` - the footprint of a static or rolling state (figs. 5.10, 6.12);
* :mod:`~workbench.tire.deflect` - the static load-deflection test (section 5.2, table 5.2);
* :mod:`~workbench.tire.roll` - steady-state rolling (section 6.5).

Every virtual test takes the :class:`~workbench.tire.model.TireModel` record, never a folder;
the figures of their results are drawn by :mod:`workbench.report.tire`.
"""
