"""The DIC stage (section 4.4.3.2, figures 4.22-4.23): the planar coupon's image pair against
the top-surface field of the planar virtual test, run with the cards the rubber and coupon stages
handed on (the coupon models' own cards where a stage did not run): ``dic run`` and ``dic
compare`` of the CLI, strain error per component and at the model's sensor points."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..coupon.inverse import read_models
from ..coupon.virtual import CouponResult, simulate
from ..dic.analysis import analyse_pair
from ..dic.compare import compare_with_fe, sensor_readings
from ..dic.images import dataset_pair, read_image
from ..errors import InputError
from ..records import to_plain
from ..report.dic import dic_section
from .base import Context, Inputs, Stage, StageOutput
from .coupon import CouponOutput
from .rubber import RubberOutput


@dataclasses.dataclass(frozen=True)
class DicOutput(StageOutput):
    virtual_test: CouponResult | None = None      # the planar virtual test the images are compared with


def run(ctx: Context, rubber: RubberOutput | None, coupon: CouponOutput | None) -> DicOutput | None:
    ds = ctx.dataset("dic")
    if ds is None:
        return None
    pair = dataset_pair(ds)
    models = read_models(ctx.fe_models / "coupons")
    if pair.coupon not in models:
        raise InputError(f"{ds.id}: specimen coupon '{pair.coupon}' has no model in "
                         f"{ctx.fe_models / 'coupons'} (has {', '.join(models)})")
    rubber_card = rubber.card if rubber is not None else None
    cord_card = coupon.card if coupon is not None else None
    model = models[pair.coupon].with_changes(
        **({"rubber": rubber_card} if rubber_card else {}),
        **({"cord_modulus_Pa": cord_card.parameters["E"]} if cord_card else {}))
    fe = simulate(model, progress=True)
    _, field = analyse_pair(read_image(pair.reference), read_image(pair.deformed), pair.settings,
                            pair.strain_window, scale_m_per_px=pair.scale_m_per_px)
    comparison = compare_with_fe(field, fe.surface_field(), pair.frame)
    readings = sensor_readings(comparison, [(x, 0.0) for x in fe.sensor_x_m], "exx",
                               radius_m=pair.settings.step_px * pair.scale_m_per_px)
    failed = int(np.count_nonzero(~np.isfinite(field.exx)))
    dic_summary = {"points": int(len(field.exx)), "failed": failed,
                   "corr_median": float(np.nanmedian(field.corr))}
    source = (f"{pair.coupon} virtual test, cord E {fe.cord_modulus_Pa / 1e6:.0f} MPa "
              f"({'coupon stage inverse fit' if cord_card else 'coupon model card'}), rubber "
              f"{'rubber stage fit' if rubber_card else 'coupon model card'}, engine {fe.engine}")
    section = dic_section(comparison, readings, source, dic_summary, ctx.figdir,
                          ctx.outdir, ds.synthetic,
                          band_m=0.5 * pair.settings.step_px * pair.scale_m_per_px,
                          notes=f"Images: dataset {ds.id}.")
    summary = {"dataset": ds.id, "synthetic": ds.synthetic, "fe_source": source,
               "dic": dic_summary, "strain_error": comparison.summary,
               "sensors": to_plain(readings), "fe_force_N": float(fe.force_N[-1])}
    return DicOutput(section, to_plain(summary), virtual_test=fe)


STAGE = Stage("dic", run, Inputs(datasets=("dic",), models=("coupons",), upstream=("rubber", "coupon")))
