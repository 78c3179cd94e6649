"""What every stage of ``reproduce`` shares: the study's context, the declaration of a stage's
inputs (the parts of its cache key) and the record it returns.

A stage is a :class:`Stage`: a name, the :class:`Inputs` it reads and a function
``run(ctx, **upstream) -> StageOutput | None`` (None: no data for it in this study). The driver
(:func:`workbench.pipeline.reproduce`) passes each stage exactly the upstream records it
declares, by name (``run(ctx, rubber=..., coupon=...)``; None where that stage gave no result), so
a stage cannot read what its cache key does not hash.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any, Callable

from ..catalogue.datasets import Dataset, find_dataset
from ..metrics.difference import difference_percent
from ..parallel import SweepOptions
from ..report import Figure, Section


@dataclasses.dataclass(frozen=True)
class Context:
    study: str
    lab_data: Path
    outdir: Path
    fe_models: Path
    sweep: SweepOptions = SweepOptions()     # how independent FE runs are spread (not a cache key)

    @property
    def model_dir(self) -> Path:
        """The study's own model folder, ``fe_models/<study>``."""
        return self.fe_models / self.study

    @property
    def figdir(self) -> Path:
        return self.outdir / "figures"

    def dataset(self, name: str) -> Dataset | None:
        """``lab_data/<study>/<name>`` if it holds a dataset.toml, else None."""
        if not (self.lab_data / self.study / name / "dataset.toml").is_file():
            return None
        return find_dataset(f"{self.study}/{name}", self.lab_data)

    def in_report(self, figures) -> tuple[Figure, ...]:
        """Figures written into :attr:`figdir` under their bare names, as paths relative to the
        report folder."""
        return tuple(dataclasses.replace(f, path=f"{self.figdir.name}/{Path(f.path).name}") for f in figures)


@dataclasses.dataclass(frozen=True)
class Inputs:
    """What a stage's result depends on besides the code: the parts of its cache key."""

    datasets: tuple[str, ...] = ()     # folders under lab_data/<study>/
    models: tuple[str, ...] = ()       # folders under fe_models/; "{study}" is the study's own
    upstream: tuple[str, ...] = ()     # stages whose records it takes (its run's keyword arguments)


@dataclasses.dataclass(frozen=True)
class StageOutput:
    """The part of every stage's record the driver uses: its report section and the plain
    summary that goes into results.json. Each stage extends it with the records it hands on."""

    section: Section
    summary: dict[str, Any]

    @property
    def synthetic(self) -> bool:
        return self.section.synthetic


def headline_row(quantity: str, unit: str, model: float | None, test: float | None, basis: str,
                 difference: float | None = None) -> dict[str, Any]:
    """One row of the report's headline table, as a stage lists it in its summary's
    ``predictions_vs_tests``: a model number beside the test number it is judged by (SI), what
    the model number is (``basis``: a fit, a blind prediction, ...), and the difference in %
    (100 (model / test - 1) unless given)."""
    return {"quantity": quantity, "unit": unit, "model": model, "test": test,
            "difference_percent": difference_percent(model, test) if difference is None else difference,
            "basis": basis}


@dataclasses.dataclass(frozen=True)
class Stage:
    name: str
    run: Callable[..., StageOutput | None]
    inputs: Inputs
    on_request: bool = False           # runs only when asked for (its FE cost is a multiple of the rest)
