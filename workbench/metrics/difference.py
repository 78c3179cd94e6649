"""How far a model number lies from the test number it is judged by."""

from __future__ import annotations


def difference_percent(model: float | None, test: float | None) -> float | None:
    """100 (model / test - 1) [%]; None when either is missing or the test number is 0."""
    if model is None or not test:
        return None
    return 100.0 * (model / test - 1.0)
