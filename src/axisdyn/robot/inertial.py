"""Rigid-body inertial data: combining parts (fixed links, payloads) and moving them between frames."""

from __future__ import annotations

import numpy as np

from axisdyn.robot.model import Link

FloatArray = np.ndarray


def inertia_tensor(ixx: float, ixy: float, ixz: float, iyy: float, iyz: float, izz: float) -> FloatArray:
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]], dtype=float)


def combine_inertials(parts: list[tuple[float, FloatArray, FloatArray]]) -> tuple[float, FloatArray, FloatArray]:
    """Mass, centre of mass and inertia at it of rigidly joined parts (each: m, com, I at com, one frame).

    >>> point = np.zeros((3, 3))
    >>> m, c, i = combine_inertials([(1.0, np.array([1.0, 0, 0]), point), (1.0, np.array([-1.0, 0, 0]), point)])
    >>> m, c.tolist(), np.diag(i).tolist()
    (2.0, [0.0, 0.0, 0.0], [0.0, 2.0, 2.0])
    """
    mass = sum(p[0] for p in parts)
    if mass == 0:
        return 0.0, np.zeros(3), sum((p[2] for p in parts), np.zeros((3, 3)))
    com = np.sum([p[0] * p[1] for p in parts], axis=0) / mass
    inertia = np.zeros((3, 3))
    for m, c, i in parts:
        d = c - com
        inertia += i + m * (float(d @ d) * np.eye(3) - np.outer(d, d))
    return mass, com, inertia


def moved(m: float, com: FloatArray, inertia: FloatArray, t: FloatArray) -> tuple[float, FloatArray, FloatArray]:
    """An inertial expressed in the frame in which ``t`` places its own frame."""
    r = t[:3, :3]
    return m, r @ com + t[:3, 3], r @ inertia @ r.T


def make_link(name: str, m: float, com: FloatArray, inertia: FloatArray) -> Link:
    sym = 0.5 * (inertia + inertia.T)
    c = (float(com[0]), float(com[1]), float(com[2]))
    rows = tuple((float(r[0]), float(r[1]), float(r[2])) for r in sym)
    return Link(name, float(m), c, rows)
