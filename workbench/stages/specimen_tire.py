"""The FE tire the FE stages run: the study's model file with the cards the specimen stages
handed on, by :data:`CARD_RULE` (the rule itself is :meth:`~workbench.tire.model.TireModel.with_cards`)."""

from __future__ import annotations

from ..tire.model import TireModel, read_tire_model
from .base import Context
from .coupon import CouponOutput
from .rubber import RubberOutput

#: how the FE stages take the specimen stages' cards (stated in the report and results.json)
CARD_RULE = ("rubber: the rubber stage's Yeoh card replaces every region whose model-file card "
             "is hyperelastic (tread, sidewall top and middle); cord: the coupon stage's inverse-fit "
             "cord modulus E replaces the carcass cord card's E, cord area and spacing stay the "
             "model's; a card pinned in tire.toml [pinned] is kept; a stage that did not run or "
             "handed on no card leaves the model file's card")


def specimen_tire(ctx: Context, rubber: RubberOutput | None,
                  coupon: CouponOutput | None) -> tuple[TireModel, TireModel] | None:
    """(the model file's TireModel, the tire the FE stages run: the specimen stages' cards in
    it), or None without a tire.toml for the study."""
    if not (ctx.model_dir / "tire.toml").is_file():
        return None
    published = read_tire_model(ctx.model_dir)
    return published, published.with_cards(rubber=rubber.card if rubber is not None else None,
                                            cord=coupon.card if coupon is not None else None)
