"""Quantities at the boundary: conversions to SI against exact definitions, and refusals."""

import math

import numpy as np
import pytest

from workbench.errors import InputError
from workbench.units import format_quantity, from_si, parse_quantity, parse_quantity_list, to_si


@pytest.mark.parametrize("text, dim, si", [
    ("10 psi", "pressure", 68947.5729316836),
    ("150 lbf", "force", 667.2332422890750),
    ("0.2 in/min", "velocity", 0.2 * 0.0254 / 60),
    ("3.4GPa", "pressure", 3.4e9),
    ("25 mph", "velocity", 11.176),
    ("4.953e5 psi", "pressure", 3.41498e9),
    ("0.000105 lbf s^2/in^4", "density", 1122.1240),
    ("12 deg", "angle", math.radians(12)),
    ("2.5 mm", "length", 2.5e-3),
    ("500 lbf/in", "stiffness", 87563.4),
    ("1 ft-lb", "moment", 1.3558179483),
])
def test_parse_to_si(text, dim, si):
    assert parse_quantity(text, dim) == pytest.approx(si, rel=1e-5)


def test_temperatures_and_round_trip():
    assert to_si(32.0, "degF") == pytest.approx(273.15)
    assert to_si(100.0, "degC") == pytest.approx(373.15)
    assert from_si(to_si(np.array([1.0, 2.0]), "psi"), "kPa") == pytest.approx([6.894757, 13.789515])


def test_lists_take_a_trailing_unit():
    assert parse_quantity_list("8,10,12,14psi", "pressure") == pytest.approx(
        [to_si(p, "psi") for p in (8, 10, 12, 14)])


@pytest.mark.parametrize("text, dim, msg", [
    ("10", "pressure", "has no unit"),
    ("10 furlongs", "length", "unknown unit 'furlongs'"),
    ("10 lbf", "pressure", "is a force, expected a pressure"),
    ("ten psi", "pressure", "cannot read quantity"),
])
def test_refusals_are_one_line(text, dim, msg):
    with pytest.raises(InputError, match=msg) as e:
        parse_quantity(text, dim)
    assert "\n" not in str(e.value)


def test_format():
    assert format_quantity(to_si(250, "lbf"), "force", "lbf") == "250 lbf"


def test_strain_rate_units():
    assert parse_quantity("0.0001 /s", "strain_rate") == pytest.approx(1e-4)
    assert parse_quantity("0.006 1/min", "strain_rate") == pytest.approx(1e-4)
