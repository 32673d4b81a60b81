"""Ball-screw stage: kinematics and the nut torque with rolling friction, eqs. (9)–(18).

References
----------
.. [1] Schonstein & Negrean (2017), eqs. (9)–(18).
.. [2] THK General Catalog, "Ball Screw — Features: high efficiency", ball-screw efficiency
   η1 = (1 − μ tan β)/(1 + μ/tan β), reverse η2 = (1 − μ/tan β)/(1 + μ tan β).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def screw_ratio(lead: float) -> float:
    r"""Angle of the rotating member per unit axial travel, eq. (10) of [1]_.

    .. math:: \frac{q_{2p}}{q_2} = \frac{2\pi}{p_p}

    Parameters
    ----------
    lead : float
        p_p, [m].

    Returns
    -------
    float
        [rad/m].

    Examples
    --------
    >>> round(screw_ratio(0.02), 6)
    314.159265
    """
    return 2.0 * np.pi / lead


def ball_screw_torque_factor(
    lead_angle: float,
    friction: float,
    contact_angle: float,
    ball_radius: float,
    radius: float,
    power_flow: ArrayLike,
) -> NDArray[np.float64]:
    r"""Torque on the rotating member per unit axial force, eqs. (15) and (18) of [1]_, both directions.

    .. math::
        \frac{T}{F} = r_p\,\frac{\cos\theta\sin\alpha_p + s\,\mu\cos\alpha_p
                                  + s\,\frac{r_b}{r_p}\,\mu\sin\theta\cos\alpha_p}
                                 {\cos\theta\cos\alpha_p - s\,\mu\sin\alpha_p}

    The first two numerator terms and the denominator are the thread with its contact normal tilted
    by θ, i.e. ``r_p tan(α_p + s φ')`` with ``tan φ' = μ/cos θ``; the third is the rolling moment
    ``N r_b μ`` of eq. (14). With ``s = -1`` this is the bracket printed in eq. (15); the paper uses
    that back-driven form for driving too (erratum, ``docs/paper.md``). Frictionless it is
    ``p_p/(2π)``.

    Parameters
    ----------
    lead_angle : float
        α_p, [rad], eq. (9).
    friction : float
        Rolling friction coefficient μ_sbp, [-] (ball screws: 0.003–0.01, [2]_).
    contact_angle : float
        θ, [rad]; manufacturers use π/4 (§3.1 of [1]_).
    ball_radius : float
        r_b, [m].
    radius : float
        Nut (pitch) radius r_p, [m].
    power_flow : array_like of {+1, -1}
        s: +1 driven from the rotating member, −1 back-driven by the axial load.

    Returns
    -------
    ndarray
        T/F, [m].

    Examples
    --------
    With θ = 0 the rolling term vanishes and the efficiency is the catalogue one [2]_:

    >>> a = np.arctan2(0.02, 2 * np.pi * 0.01)
    >>> eta = 0.02 / (2 * np.pi) / float(ball_screw_torque_factor(a, 0.005, 0.0, 0.0, 0.01, 1))
    >>> bool(round(eta, 6) == round((1 - 0.005 * np.tan(a)) / (1 + 0.005 / np.tan(a)), 6))
    True
    """
    s = np.asarray(power_flow, dtype=float)
    ca, sa = np.cos(lead_angle), np.sin(lead_angle)
    ct, st = np.cos(contact_angle), np.sin(contact_angle)
    numerator = ct * sa + s * friction * ca + s * (ball_radius / radius) * friction * st * ca
    denominator = ct * ca - s * friction * sa
    return np.asarray(radius * numerator / denominator, dtype=float)
