"""The drive motor (sizing parameters come with the sizing module)."""

from __future__ import annotations

from dataclasses import dataclass

from axisdyn.errors import require_nonnegative


@dataclass(frozen=True)
class Motor:
    """Motor seen by the dynamics: its rotor inertia.

    Parameters
    ----------
    rotor_inertia : float
        [kg·m²]; it turns with the first stage's input (eq. 27 lumps it with the worm).
    """

    rotor_inertia: float = 0.0

    def __post_init__(self) -> None:
        require_nonnegative("rotor_inertia", self.rotor_inertia, "kg*m^2")
