"""Quantities in configs: plain SI numbers or strings with units ("20 mm", "45 deg"), parsed by pint.

pint is imported only when a string has to be parsed, so configs of plain numbers start faster.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache
from typing import Any


@cache
def _registry() -> Any:
    import pint

    try:  # the parsed-definitions cache halves the registry's start-up time
        return pint.UnitRegistry(autoconvert_offset_to_baseunit=True, cache_folder=":auto:")
    except Exception:  # an unwritable cache folder must not stop a run
        return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


def _describe(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return repr(value)
    return repr(value) if not isinstance(value, list | dict) else type(value).__name__ + " " + repr(value)[:40]


def to_si(value: object, unit: str) -> float:
    """Convert a config value to a float in ``unit`` (SI).

    >>> to_si("20 mm", "m"), to_si(3, "kg"), round(to_si("45 deg", "rad"), 12)
    (0.02, 3.0, 0.785398163397)
    >>> to_si("5 kg", "m")
    Traceback (most recent call last):
    ...
    ValueError: expected a quantity in m ([length]), got '5 kg' ([mass])
    """
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        raise ValueError(
            f"expected a number (SI, {unit}) or a quantity string such as '1 {unit}', got {_describe(value)}"
        )
    if isinstance(value, int | float):
        return float(value)
    ureg = _registry()
    import pint

    try:
        q = ureg.Quantity(value.strip())
    except Exception as exc:  # pint raises several unrelated types for bad strings
        raise ValueError(f"cannot read {value!r} as a quantity in {unit} ({type(exc).__name__})") from None
    target = ureg.Unit(unit)
    if isinstance(q, int | float):  # a number written as a string: SI, like a plain number
        return float(q)
    if q.unitless:
        return float(q.magnitude)
    try:
        return float(q.to(target).magnitude)
    except pint.DimensionalityError:
        have = q.dimensionality if hasattr(q, "dimensionality") else "dimensionless"
        raise ValueError(
            f"expected a quantity in {unit} ({target.dimensionality or 'dimensionless'}), got {value!r} "
            f"({have or 'dimensionless'})"
        ) from None


def quantity(unit: str) -> Callable[[object], float]:
    """A pydantic before-validator converting to ``unit``."""

    def convert(value: object) -> float:
        return to_si(value, unit)

    return convert


def quantity_or_free(unit: str) -> Callable[[object], float | None]:
    """Like :func:`quantity`, but the string ``"free"`` gives ``None`` (a value the solver determines)."""

    def convert(value: object) -> float | None:
        if isinstance(value, str) and value.strip().lower() == "free":
            return None
        return to_si(value, unit)

    return convert
