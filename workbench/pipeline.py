"""The whole workflow of a study: lab data -> stage records -> report.

``reproduce("hoosier_lc0")`` runs every stage of :data:`workbench.stages.STAGES` whose data is in
``lab_data/<study>/``, and writes ``reports/<study>/index.html`` plus ``results.json`` (every
number of the report, SI). Each stage declares what it reads (:class:`~workbench.stages.Inputs`:
datasets, model folders, upstream stages) and gets exactly those upstream records; its result is
cached under the digest of those inputs (:mod:`workbench.cache`), so a second ``reproduce`` with
nothing changed re-renders from the cache, and a changed input re-runs only the stages that read
it and those downstream. This module is the driver only: stage order and selection, the cache,
the summary table and the page; what a stage computes lives in its own module.
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time
from pathlib import Path

from tqdm import tqdm

from .cache import StageCache, code_version, digest_json, snapshot, tree_digest
from .catalogue.datasets import dataset_digest, lab_data_root
from .errors import InputError
from .parallel import SweepOptions
from .records import to_plain, write_atomic
from .report.html import write_report
from .stages import STAGES, Context, Stage, StageOutput


def stage_names() -> list[str]:
    return [s.name for s in STAGES]


def _stage(name: str) -> Stage | None:
    return next((s for s in STAGES if s.name == name), None)


def stage_inputs(ctx: Context, name: str, keys: dict[str, str | None]) -> dict | None:
    """The plain document of everything stage ``name`` reads (its key is this document's
    digest): datasets with their digests and file hashes, model folders, upstream keys (None:
    the upstream stage gave no result), the code version and the roots. None when the stage is
    unknown or an upstream result it takes could not be cached (``keys[u]`` None)."""
    stage = _stage(name)
    if stage is None:
        return None
    decl = stage.inputs
    if any(u in keys and keys[u] is None for u in decl.upstream):
        return None
    datasets = {}
    for d in decl.datasets:
        ds = ctx.dataset(d)
        datasets[d] = None if ds is None else {
            "id": ds.id, "digest": dataset_digest(ds), "synthetic": ds.synthetic,
            "files": {f.path: f.sha256 for f in ds.files}}
    models = {m.format(study=ctx.study): tree_digest(ctx.fe_models / m.format(study=ctx.study))
              for m in decl.models}
    return {"stage": name, "workbench": code_version(), "datasets": datasets, "models": models,
            "upstream": {u: keys.get(u) for u in decl.upstream},
            "roots": {"lab_data": str(ctx.lab_data), "fe_models": str(ctx.fe_models), "report": str(ctx.outdir)}}


def prediction_rows(summaries: dict[str, dict]) -> list[dict]:
    """The report's headline table: the rows each stage lists in its summary's
    ``predictions_vs_tests`` (:func:`~workbench.stages.base.headline_row`: a model number beside
    the test number it is judged by, SI, and its basis), in workflow order, each named by its
    stage."""
    return [{"stage": name, **{k: v for k, v in r.items() if k != "stage"}}
            for name, s in summaries.items() for r in s.get("predictions_vs_tests", ())]


def _chosen(stages: list[str] | None, force: list[str] | None, uncertainty: bool) -> list[Stage]:
    """The stages to run, in workflow order: those named, or all but the on-request ones
    (with ``uncertainty``: all)."""
    for what, names in (("stage", stages), ("--force stage", force)):
        unknown = sorted(set(names or ()) - set(stage_names()))
        if unknown:
            raise InputError(f"unknown {what}(s) {', '.join(unknown)} (known: {', '.join(stage_names())})")
    if stages is not None:
        return [s for s in STAGES if s.name in stages]
    return [s for s in STAGES if uncertainty or not s.on_request]


def reproduce(study: str, outdir: str | Path | None = None, lab_data: str | Path | None = None,
              fe_models: str | Path | None = None, progress: bool = True,
              stages: list[str] | None = None, force: list[str] | None = None,
              cache: bool = True, sweep: SweepOptions = SweepOptions(),
              uncertainty: bool = False) -> dict:
    """Run the stages of ``study`` (all, or those named); write the report and ``results.json``.

    Each stage whose inputs are unchanged is taken from the cache of the report folder
    (:mod:`workbench.cache`) instead of running; ``force`` names stages that run anyway;
    ``cache=False`` runs everything and stores nothing; the on-request stages run with
    ``uncertainty`` or when named in ``stages``. Returns what results.json holds; which stages
    ran and which came from the cache goes to stderr.
    """
    root = lab_data_root(lab_data)
    if not (root / study).is_dir():
        raise InputError(f"no study '{study}' in {root}")
    ctx = Context(study, root, Path(outdir or Path("reports") / study).resolve(),
                  Path(fe_models or root.parent / "fe_models").resolve(), sweep)
    ctx.outdir.mkdir(parents=True, exist_ok=True)
    chosen = _chosen(stages, force, uncertainty)
    store = StageCache(ctx.outdir) if cache else None
    done: dict[str, StageOutput] = {}
    keys: dict[str, str | None] = {}
    inputs: dict[str, dict] = {}
    bar = tqdm(chosen, desc=f"{study}", unit="stage", disable=not progress, file=sys.stderr)
    for stage in bar:
        name = stage.name
        bar.set_postfix_str(name)
        doc = stage_inputs(ctx, name, keys)
        key = None if doc is None else digest_json(doc)
        t0 = time.perf_counter()
        r = store.load(name, key) if store and key and name not in (force or ()) else None
        note = "from the cache"
        if r is None:
            before = snapshot(ctx.outdir) if store and key else None
            r = stage.run(ctx, **{u: done.get(u) for u in stage.inputs.upstream})
            note = f"ran in {time.perf_counter() - t0:.1f} s"
            if r is not None and before is not None:
                why = store.store(name, key, r, before)
                if why:
                    key, note = None, f"{note}, not cached: {why}"
            elif r is not None and store:
                note += ", not cached: an upstream result it takes was not cached"
        if r is None:
            continue
        done[name], keys[name] = r, key
        inputs[name] = {"key": key, **{k: v for k, v in (doc or {}).items() if k != "stage"}}
        if progress:
            tqdm.write(f"workbench: {name}: {note}", file=sys.stderr)
    sections = []
    for name, r in done.items():   # synthetic where any of its data, or of a result it took, is
        own = any(d and d["synthetic"] for d in inputs[name].get("datasets", {}).values())
        took = any(done[u].synthetic for u in inputs[name].get("upstream", {}) if u in done)
        sections.append(dataclasses.replace(r.section, synthetic=r.section.synthetic or own or took))
    stage_summaries = {name: r.summary for name, r in done.items()}
    rows = prediction_rows(to_plain(stage_summaries))
    index = write_report(sections, ctx.outdir, f"{study}: tire characterisation report", summary=rows,
                         inputs=[inputs[name] for name in done])
    summary = {"study": study, "report": str(index), "predictions_vs_tests": rows,
               "stages": stage_summaries, "inputs": inputs}
    write_atomic(ctx.outdir / "results.json", json.dumps(to_plain(summary), indent=1, allow_nan=False))
    return to_plain(summary)
