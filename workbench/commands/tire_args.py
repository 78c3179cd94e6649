"""The options every ``workbench tire`` command shares: the model folder, the card overrides
(a card file, or a dataset whose specimen-stage fit gives the card), the FE engine and the ring."""

from __future__ import annotations

from pathlib import Path

from ..catalogue.datasets import dataset_digest, fe_models_root, find_dataset, lab_data_root
from ..coupon.inverse import fit_cord_modulus, read_curves, read_models
from ..errors import SolverError
from ..materials.card import read_card
from ..materials.fit import fit_hyperelastic
from ..stages import coupon as coupon_stage
from ..stages import rubber as rubber_stage
from ..tire.model import CardOrigin, card_origin, read_tire_model


def add_ring_arg(a) -> None:
    a.add_argument("--mesh", choices=("sweep", "full"), default="sweep",
                   help="3D ring of deflect: sweep: 5 deg ring elements over +/-25 deg of the contact, "
                        "30 deg elsewhere (40 k DOFs, default); full: the ring of tire.toml [mesh]")


def add_model_args(a, engine: bool = False) -> None:
    """The model folder, the card overrides (issue 11) and, for the solves, the FE engine."""
    a.add_argument("model", help="model folder with tire.toml (e.g. fe_models/hoosier_lc0)")
    a.add_argument("--rubber-card", metavar="CARD",
                   help="hyperelastic card TOML (e.g. from `materials fit --out`), or a tensile "
                        "dataset id (hoosier_lc0/tensile: its Yeoh card by the rubber stage's rule), "
                        "for every region whose model-file card is hyperelastic, unless pinned in tire.toml")
    a.add_argument("--cord-card", metavar="CARD",
                   help="rebar card TOML, or a coupon dataset id (hoosier_lc0/coupons: the inverse fit "
                        "of TC0D + TC90D with the coupon models of fe_models/coupons and the rubber card "
                        "given, about a minute), whose cord modulus E replaces the carcass cord card's "
                        "(cord area and spacing stay the model's), unless pinned")
    if engine:
        a.add_argument("--engine", choices=("kernel", "sfepy"), default="kernel",
                       help="FE engine: the compiled kernel (default: 0.05 s per Newton iteration on a 20 k-DOF "
                            "coupon against SfePy's 0.59 s) or SfePy's own terms (the reference, the same "
                            "model: to cross-check a static result)")


def tire_of_args(args):
    """The TireModel record of ``args.model`` with the cards of --rubber-card / --cord-card."""
    tire = read_tire_model(args.model)
    given = {}
    for key in ("rubber", "cord"):
        path = getattr(args, f"{key}_card", None)
        if key == "rubber" and path and not Path(path).exists():
            given[key] = fitted_rubber_card(path)
        elif key == "cord" and path and not Path(path).exists():
            given[key] = fitted_cord_card(path, given.get("rubber"))
        elif path:
            card = read_card(path)
            given[key], given[f"{key}_origin"] = card, card_origin(path, card)
    return tire.with_cards(**given) if given else tire


def fitted_cord_card(dataset_id: str, rubber):
    """The coupon stage's cord card of a coupon dataset (its inverse fit, with ``rubber``, the
    rubber card given, or the coupon models' own)."""
    ds = find_dataset(dataset_id)
    models = read_models(fe_models_root() / "coupons")
    if rubber is not None:
        models = {k: m.with_changes(rubber=rubber) for k, m in models.items()}
    fit = fit_cord_modulus(models, read_curves(ds.root), progress=True)
    return coupon_stage.fe_card(fit, f"{ds.id.replace('/', '_')}_cord", ds.id, dataset_digest(ds))


def fitted_rubber_card(dataset_id: str):
    """The rubber stage's card of a tensile dataset: its Yeoh fit, if Drucker-stable."""
    ds = find_dataset(dataset_id)
    large, _ = rubber_stage.large_strain_curves(ds, lab_data_root())
    card, refused = rubber_stage.fe_card(fit_hyperelastic("yeoh", large, error="relative"),
                                         f"{ds.id.replace('/', '_')}_yeoh", ds, dataset_digest(ds))
    if card is None:
        raise SolverError(f"--rubber-card {dataset_id}: {refused}")
    return card


def cards_text(cards: dict) -> str:
    return "\n".join(f"  {k}: {CardOrigin.from_dict(c['origin']).describe()}" for k, c in cards.items())
