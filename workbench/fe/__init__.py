"""The FE layer on SfePy: solid bodies for anyone (coupons, tires); knows nothing of either.

    mesh.HexMesh / layered_box / layered_plan      structured layered hexahedra, named regions
                                                   and node sets, VTU output (meshio)
    model.Body(mesh, {region: MaterialCard}, plies) -> model.FEModel(body)
                                                   residual(x), tangent(x), residual_of_plies(x)
    model.RebarPly                                 cords in a ply's host cells (eq. 4.29)
    terms                                          our SfePy terms: dw_tl_rebar, dw_tl_he_svk,
                                                   dw_tl_he_yeoh_up (fused rubber)
    solver.LoadPath(system, [Dirichlet], extra=Extra, ties=[Tie])
                                                   Newton with predictor, line search, cut-back,
                                                   pardiso; SolveLog; SolverError on failure
    laminate                                       classical laminate theory (rebar check)
    pressure, contact, axisym                      follower pressure, road contact and wedge /
                                                   sector ties as solver Extra / Tie hooks

SfePy is imported only through :mod:`workbench.fe.sfepy_env` (quietly, on first use).
"""
