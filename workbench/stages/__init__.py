"""The stages of ``workbench reproduce``, one module each, in the order of the workflow.

    rubber       tensile/           -> hyperelastic fits, the rubber card (section 4.4.1)
    coupon       coupons/           -> cord modulus by inverse FE, the cord card (sections 4.4.2-4.4.3)
    dic          dic/               -> DIC of the planar coupon against its virtual test (4.4.3.2)
    tire_model   fe_models/<study>  -> inflation vs PHB, the virtual load-deflection test (5.1-5.2)
    static_tire  load_deflection/   -> the tests' spring rates, table 5.3 (5.2)
    flat_track   flat_track/        -> curves, metrics, Magic Formula, .tir (chapter 6)
    rolling      the cards + curves -> FE steady rolling against the flat-track tests (6.5)
    uncertainty  uncertainty.toml   -> Morris ranking and band of the spring rate (on request)

Each module defines its output record (a :class:`~workbench.stages.base.StageOutput` with the
records it hands on) and ``STAGE`` (:class:`~workbench.stages.base.Stage`: name, run function,
declared inputs). A later capability adds its module here and its ``STAGE`` to :data:`STAGES`.
"""

from . import coupon, dic, flat_track, rolling, rubber, static_tire, tire_model, uncertainty
from .base import Context, Inputs, Stage, StageOutput

#: the stages in the order of the workflow: a stage's upstream stages come before it
STAGES: tuple[Stage, ...] = (rubber.STAGE, coupon.STAGE, dic.STAGE, tire_model.STAGE, static_tire.STAGE,
                             flat_track.STAGE, rolling.STAGE, uncertainty.STAGE)

__all__ = ["STAGES", "Context", "Inputs", "Stage", "StageOutput"]
