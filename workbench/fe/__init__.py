"""The FE layer: solid bodies for anyone (coupons, tires); knows nothing of either.

    mesh.HexMesh / layered_box / layered_plan      structured layered hexahedra, named regions
                                                   and node sets, VTU output (meshio)
    body.Body(mesh, {region: MaterialCard}, plies) -> model.FEModel(body, engine=...)
                                                   residual(x), tangent(x), residual_of_plies(x)
    body.RebarPly                                  cords in a ply's host cells (eq. 4.29)
    kernel                                         engine "kernel" (default): our compiled
                                                   total-Lagrangian hexahedral kernel (numba)
    sfepy_body, terms                              engine "sfepy": SfePy's terms plus ours
                                                   (dw_tl_rebar, dw_tl_he_svk), the reference
    solver.LoadPath(system, [Dirichlet], extra=Extra, ties=[Tie])
                                                   Newton with predictor, line search, cut-back,
                                                   modified Newton near convergence, pardiso;
                                                   SolveLog; SolverError on failure
    linear                                         pardiso (analysis reused per pattern), the
                                                   growing pattern, pressure condensation
    streamline                                     the axle frame's kinematics: streamline
                                                   operator d/dtheta, revolved ring (verification)
    rolling                                        steady-state transport: inertia, regularised
                                                   friction, continuation over rolling states
    laminate                                       classical laminate theory (rebar check)
    pressure, contact, axisym                      follower pressure, road contact and wedge /
                                                   sector ties as solver Extra / Tie hooks

Why two engines. Every command runs the compiled kernel by default: on the 20 k-DOF coupon
SfePy's generic tangent took 0.59 s per Newton iteration against 0.038 s for its residual
(0.31 s of it the element-matrix kernel, 0.13 s its assembly), while the kernel assembles the
same tangent about 12-25 x faster (TC90D default mesh, 8 k DOFs: 0.008 s against 0.097 s per
iteration, measured 2026-12-17). SfePy is the reference: its own terms (plus ours registered on
it), checked against the kernel to 1e-10 in residual and tangent, and selectable by users to
cross-check any static result: ``workbench coupon simulate MODEL --engine sfepy`` and
``workbench tire inflate|deflect MODEL --engine sfepy`` solve the same model through SfePy, and
every result names the engine that produced it. Rolling terms are Extra hooks of the Newton
driver and so run on either engine.

SfePy is needed by the reference engine only (HexMesh.to_sfepy) and imported only through
:mod:`workbench.fe.sfepy_env` (quietly, on first use).
"""
