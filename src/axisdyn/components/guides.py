"""Linear guides of the translating carriage, eqs. (22)–(26)."""

from __future__ import annotations

from dataclasses import dataclass

from axisdyn.errors import require_nonnegative, require_positive


@dataclass(frozen=True)
class LinearGuides:
    """Two guides at lever arm ``lever_arm`` either side of the axis, with sliding friction.

    Parameters
    ----------
    friction : float
        μ_2T, sliding friction coefficient, [-] (the paper: 0.007).
    lever_arm : float
        d_2, distance from the axis to each guide, [m]; the guides react the screw torque and the
        load moment about the axis as a couple of this arm (eq. 22).
    """

    friction: float = 0.0
    lever_arm: float = 0.05

    def __post_init__(self) -> None:
        require_nonnegative("friction", self.friction)
        require_positive("lever_arm", self.lever_arm, "m")
