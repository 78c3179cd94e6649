"""The FE layer: solid bodies for anyone (coupons, tires); knows nothing of either.

    mesh.HexMesh / layered_box / layered_plan      structured layered hexahedra, named regions
                                                   and node sets, VTU output (meshio)
    model.Body(mesh, {region: MaterialCard}, plies) -> model.FEModel(body, engine=...)
                                                   residual(x), tangent(x), residual_of_plies(x)
    model.RebarPly                                 cords in a ply's host cells (eq. 4.29)
    kernel                                         engine "kernel" (default): our compiled
                                                   total-Lagrangian hexahedral kernel (numba)
    sfepy_body, terms                              engine "sfepy": SfePy's terms plus ours
                                                   (dw_tl_rebar, dw_tl_he_svk), the reference
    solver.LoadPath(system, [Dirichlet], extra=Extra, ties=[Tie])
                                                   Newton with predictor, line search, cut-back,
                                                   modified Newton near convergence, pardiso;
                                                   SolveLog; SolverError on failure
    laminate                                       classical laminate theory (rebar check)
    pressure, contact, axisym                      follower pressure, road contact and wedge /
                                                   sector ties as solver Extra / Tie hooks

SfePy is needed by the reference engine only (HexMesh.to_sfepy) and imported only through
:mod:`workbench.fe.sfepy_env` (quietly, on first use).
"""
