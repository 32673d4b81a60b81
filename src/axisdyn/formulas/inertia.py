"""Mass moments of inertia of transmission parts, eq. (16).

References
----------
.. [1] Schonstein & Negrean (2017), eq. (16).
"""

from __future__ import annotations


def disc_inertia(mass: float, radius: float) -> float:
    r"""Axial moment of inertia of a solid disc or cylinder, the approximation of eq. (16) of [1]_.

    .. math:: I = \frac{M r^2}{2}

    Parameters
    ----------
    mass : float
        [kg].
    radius : float
        [m].

    Returns
    -------
    float
        [kg·m²].

    Examples
    --------
    >>> round(disc_inertia(0.352, 0.025), 12)
    0.00011
    """
    return mass * radius**2 / 2.0
