"""Quantities with units at the boundary; SI inside, always.

Lab files and command lines speak psi, lbf, in/min, mph; the workbench converts them once, here,
into m, N, Pa, kg, s, rad (temperatures in K) and never again. The set of units is closed and
explicit: an unknown unit is an error, never a guess.

    >>> parse_quantity("10 psi", "pressure")
    68947.57293168...
    >>> format_quantity(1112.06, "force", "lbf")
    '250 lbf'
"""

from __future__ import annotations

import math
import re

from .errors import InputError

_IN = 0.0254
_LBF = 4.4482216152605
_PSI = _LBF / _IN**2

# unit -> (dimension, factor to SI); temperatures handled separately (offsets).
UNITS: dict[str, tuple[str, float]] = {
    # length
    "m": ("length", 1.0), "cm": ("length", 1e-2), "mm": ("length", 1e-3), "um": ("length", 1e-6),
    "in": ("length", _IN), "inch": ("length", _IN), "ft": ("length", 0.3048),
    # area
    "m^2": ("area", 1.0), "mm^2": ("area", 1e-6), "cm^2": ("area", 1e-4), "in^2": ("area", _IN**2),
    # force ("lb" is force in load-frame and TTC exports)
    "N": ("force", 1.0), "kN": ("force", 1e3), "lbf": ("force", _LBF), "lb": ("force", _LBF),
    "kgf": ("force", 9.80665),
    # pressure and stress
    "Pa": ("pressure", 1.0), "kPa": ("pressure", 1e3), "MPa": ("pressure", 1e6),
    "GPa": ("pressure", 1e9), "psi": ("pressure", _PSI), "ksi": ("pressure", 1e3 * _PSI),
    "bar": ("pressure", 1e5), "N/mm^2": ("pressure", 1e6), "kgf/cm^2": ("pressure", 9.80665e4),
    # time
    "s": ("time", 1.0), "sec": ("time", 1.0), "ms": ("time", 1e-3), "min": ("time", 60.0),
    "h": ("time", 3600.0),
    # velocity
    "m/s": ("velocity", 1.0), "mm/s": ("velocity", 1e-3), "mm/min": ("velocity", 1e-3 / 60),
    "in/s": ("velocity", _IN), "in/min": ("velocity", _IN / 60), "mph": ("velocity", 0.44704),
    "kph": ("velocity", 1 / 3.6), "km/h": ("velocity", 1 / 3.6),
    # strain rate
    "1/s": ("strain_rate", 1.0), "/s": ("strain_rate", 1.0), "1/min": ("strain_rate", 1 / 60.0),
    # frequency
    "Hz": ("frequency", 1.0), "kHz": ("frequency", 1e3),
    # angle and angular velocity
    "rad": ("angle", 1.0), "deg": ("angle", math.pi / 180),
    "rad/s": ("angular_velocity", 1.0), "rpm": ("angular_velocity", 2 * math.pi / 60),
    # moment
    "N-m": ("moment", 1.0), "N*m": ("moment", 1.0), "Nm": ("moment", 1.0),
    "ft-lb": ("moment", 0.3048 * _LBF), "ft-lbf": ("moment", 0.3048 * _LBF),
    "in-lb": ("moment", _IN * _LBF), "lbf-in": ("moment", _IN * _LBF),
    # stiffness
    "N/m": ("stiffness", 1.0), "N/mm": ("stiffness", 1e3), "lbf/in": ("stiffness", _LBF / _IN),
    # mass and density
    "kg": ("mass", 1.0), "g": ("mass", 1e-3), "lbf s^2/in": ("mass", _LBF / _IN),
    "kg/m^3": ("density", 1.0), "g/cm^3": ("density", 1e3),
    "lbf s^2/in^4": ("density", _LBF / _IN**4),
    # dimensionless
    "1": ("dimensionless", 1.0), "-": ("dimensionless", 1.0), "mm/mm": ("dimensionless", 1.0),
    "in/in": ("dimensionless", 1.0), "m/m": ("dimensionless", 1.0), "%": ("dimensionless", 0.01),
}

_TEMPERATURE = {"K": (1.0, 0.0), "degC": (1.0, 273.15), "C": (1.0, 273.15),
                "degF": (5.0 / 9.0, 273.15 - 32.0 * 5.0 / 9.0), "F": (5.0 / 9.0, 273.15 - 32.0 * 5.0 / 9.0)}

_ALIASES = {"lbs": "lb", "psig": "psi", "inches": "in", "sec.": "s", "newton": "N", "N.m": "N-m",
            "lb-ft": "ft-lb", "lbf-ft": "ft-lb", "mm²": "mm^2", "in²": "in^2", "°": "deg",
            "degrees": "deg", "°C": "degC", "°F": "degF",
            "deg C": "degC", "deg F": "degF", "deg c": "degC", "deg f": "degF", "mm/mm%": "%", "none": "1", "": "1"}

_NUMBER = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")


def _caseless() -> dict[str, str]:
    """Lower-case spelling -> the table's, for every unit whose lower case is its own (``psi``
    for ``PSI``, ``kPa`` for ``KPA``); a lower case two units share (none today) is left out,
    so the exact spelling is needed for those."""
    names = list(UNITS) + list(_TEMPERATURE) + list(_ALIASES)
    seen: dict[str, set[str]] = {}
    for n in names:
        seen.setdefault(n.lower(), set()).add(_ALIASES.get(n, n))
    return {k: next(iter(v)) for k, v in seen.items() if len(v) == 1}


def canonical_unit(unit: str) -> str:
    """The table's spelling of ``unit`` (strips parentheses and brackets, resolves aliases);
    case is ignored where it is not needed to tell units apart (``10 PSI``, ``5 MM``)."""
    u = unit.strip().strip("()[]").strip()
    if u in _ALIASES:
        return _ALIASES[u]
    if u in UNITS or u in _TEMPERATURE or u in _OTHER_UNITS:
        return u
    return _CASELESS.get(u.lower(), u)


_CASELESS = _caseless()
#: real units whose spelling differs from one of ours only in case: never read as ours
#: (millipascal is not megapascal); they are unknown to the workbench
_OTHER_UNITS = frozenset({"mPa", "Mm", "Ms", "mN"})


def dimension_of(unit: str) -> str:
    """Physical dimension of a unit name; raises InputError for an unknown unit."""
    u = canonical_unit(unit)
    if u in UNITS:
        return UNITS[u][0]
    if u in _TEMPERATURE:
        return "temperature"
    raise InputError(f"unknown unit '{unit}' (known: {', '.join(sorted(UNITS))}, degC, degF, K)")


def to_si(value, unit: str, dimension: str | None = None):
    """Convert ``value`` (scalar or numpy array) in ``unit`` to SI.

    ``dimension``, when given, is checked: a force where a length is expected is an error.
    """
    u = canonical_unit(unit)
    dim = dimension_of(u)
    if dimension is not None and dim != dimension:
        raise InputError(f"unit '{unit}' is {_a(dim)}, expected {_a(dimension)}")
    if dim == "temperature":
        scale, offset = _TEMPERATURE[u]
        return value * scale + offset
    return value * UNITS[u][1]


def from_si(value, unit: str):
    """Convert an SI ``value`` to ``unit`` (for reports and lab-facing output)."""
    u = canonical_unit(unit)
    dim = dimension_of(u)
    if dim == "temperature":
        scale, offset = _TEMPERATURE[u]
        return (value - offset) / scale
    return value / UNITS[u][1]


def parse_quantity(text: str | float | int, dimension: str, default_unit: str | None = None) -> float:
    """Parse ``"10 psi"``, ``"3.4GPa"``, ``"0.2 in/min"`` into SI.

    A bare number is accepted only when ``default_unit`` is given (dimensionless quantities pass
    ``default_unit="1"``); otherwise the unit is required, because a silent guess between psi and
    kPa is exactly the error a lab makes.
    """
    if isinstance(text, (int, float)):
        if default_unit is None:
            raise InputError(f"quantity {text!r} has no unit; expected {_a(dimension)} such as "
                             f"'{_example(dimension)}'")
        return float(to_si(float(text), default_unit, dimension))
    m = _NUMBER.match(str(text))
    if not m:
        raise InputError(f"cannot read quantity '{text}': expected a number and a unit, "
                         f"e.g. '{_example(dimension)}'")
    number, unit = float(m.group(1)), m.group(2)
    if not unit:
        if default_unit is None:
            raise InputError(f"quantity '{text}' has no unit; expected {_a(dimension)} such as "
                             f"'{_example(dimension)}'")
        unit = default_unit
    return float(to_si(number, unit, dimension))


def parse_positive(text: str | float | int, dimension: str, what: str,
                   default_unit: str | None = None) -> float:
    """:func:`parse_quantity` of a quantity that is physically positive (a density, pressure,
    radius, load, length per pixel); ``what`` names it in the error (``--fnomin``)."""
    try:
        value = parse_quantity(text, dimension, default_unit)
    except InputError as exc:
        raise InputError(f"{what}: {exc.message}") from None
    if not (value > 0 and math.isfinite(value)):
        raise InputError(f"{what} must be a positive {dimension}, got '{text}'")
    return value


def parse_quantity_list(text: str, dimension: str, default_unit: str | None = None) -> list[float]:
    """``"8,10,12,14psi"`` or ``"8 psi, 10 psi"``: a trailing unit applies to bare numbers."""
    parts = [p.strip() for p in str(text).split(",") if p.strip()]
    if not parts:
        raise InputError(f"empty list of {dimension} values")
    m = _NUMBER.match(parts[-1])
    trailing = m.group(2) if m and m.group(2) else default_unit
    return [parse_quantity(p, dimension, default_unit=trailing) for p in parts]


def format_quantity(value_si: float, dimension: str, unit: str, digits: int = 4) -> str:
    """``format_quantity(68947.6, "pressure", "psi") -> '10 psi'`` (significant digits)."""
    if dimension_of(unit) != dimension:
        raise InputError(f"unit '{unit}' is not a {dimension}")
    return f"{from_si(value_si, unit):.{digits}g} {canonical_unit(unit)}"


def _a(dimension: str) -> str:
    return f"{'an' if dimension[0] in 'aeiou' else 'a'} {dimension}"


def _example(dimension: str) -> str:
    return {"density": "1150 kg/m^3", "angular_velocity": "600 rpm", "moment": "10 N-m",
            "pressure": "10 psi", "force": "150 lbf", "length": "2.5 mm", "velocity": "0.2 in/min",
            "angle": "1 deg", "time": "10 s", "stiffness": "500 lbf/in"}.get(dimension, "1")
