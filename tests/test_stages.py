"""The stages' declarations: each run function takes exactly the upstream records its inputs
declare (so its cache key hashes all it can read), upstream stages come first, and every
stage's output record extends StageOutput."""

import dataclasses
import inspect
import typing

from workbench.stages import STAGES, StageOutput


def test_a_stage_takes_exactly_what_it_declares():
    order = [s.name for s in STAGES]
    for s in STAGES:
        params = list(inspect.signature(s.run).parameters)
        assert params == ["ctx", *s.inputs.upstream], s.name
        assert all(order.index(u) < order.index(s.name) for u in s.inputs.upstream), s.name


def test_every_stage_returns_a_record_extending_stage_output():
    for s in STAGES:
        returned = typing.get_type_hints(s.run)["return"]
        (output,) = [t for t in typing.get_args(returned) if t is not type(None)]
        assert issubclass(output, StageOutput) and dataclasses.is_dataclass(output), s.name
        assert output.__dataclass_params__.frozen, s.name


def test_names_are_unique_and_only_the_uncertainty_stage_waits_to_be_asked():
    names = [s.name for s in STAGES]
    assert len(set(names)) == len(names)
    assert [s.name for s in STAGES if s.on_request] == ["uncertainty"]
