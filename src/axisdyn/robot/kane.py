"""An independent model of the same chain with SymPy's KanesMethod, for cross-checks and benchmarks.

It builds frames, points and rigid bodies with ``sympy.physics.mechanics`` from a
:class:`~axisdyn.robot.model.SerialRobot` (origin, axis, link inertia; post transforms must be
identity, i.e. URDF-style chains) and returns a function giving the joint forces without gravity,
``−Fr*`` of Kane's equations.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import sympy as sp
from sympy.physics import mechanics as me

from axisdyn.robot.model import SerialRobot


def kanes_method(robot: SerialRobot) -> tuple[Any, Any, list[Any], list[Any]]:
    """(KanesMethod, Fr*, q, u) for ``robot``; joints' ``post`` transforms must be identity."""
    n = robot.dof
    qs = me.dynamicsymbols(f"q0:{n}")
    us = me.dynamicsymbols(f"u0:{n}")
    t = me.dynamicsymbols._t
    to_u = {sp.diff(x, t): u for x, u in zip(qs, us, strict=True)}
    frame = me.ReferenceFrame("N")
    origin = me.Point("O")
    origin.set_vel(frame, 0)
    parent_frame, parent_point = frame, origin
    bodies = []
    for i, jt in enumerate(robot.joints):
        if not np.allclose(jt.post, np.eye(4)):
            raise ValueError("kanes_method needs URDF-style joints (no DH post transform)")
        a = me.ReferenceFrame(f"A{i}")
        a.orient_explicit(parent_frame, sp.Matrix(jt.origin[:3, :3]))
        offset = sum(
            (
                float(v) * e
                for v, e in zip(jt.origin[:3, 3], (parent_frame.x, parent_frame.y, parent_frame.z), strict=True)
            ),
            me.Vector(0),
        )
        p_joint = parent_point.locatenew(f"J{i}", offset)
        axis = float(jt.axis[0]) * a.x + float(jt.axis[1]) * a.y + float(jt.axis[2]) * a.z
        b = me.ReferenceFrame(f"B{i}")
        if jt.revolute:
            b.orient_axis(a, axis, qs[i])
            b.set_ang_vel(a, us[i] * axis)
            p_link = p_joint
        else:
            b.orient_axis(a, axis, 0)
            p_link = p_joint.locatenew(f"P{i}", qs[i] * axis)
        p_link.set_vel(frame, p_link.pos_from(origin).dt(frame).subs(to_u))
        c = jt.link.com_vector
        com = p_link.locatenew(f"C{i}", float(c[0]) * b.x + float(c[1]) * b.y + float(c[2]) * b.z)
        com.set_vel(frame, com.pos_from(origin).dt(frame).subs(to_u))
        im = jt.link.inertia_matrix
        inertia = me.inertia(b, *(float(v) for v in (im[0, 0], im[1, 1], im[2, 2], im[0, 1], im[1, 2], im[0, 2])))
        bodies.append(me.RigidBody(f"L{i}", com, b, float(jt.link.mass), (inertia, com)))
        parent_frame, parent_point = b, p_link
    kane = me.KanesMethod(frame, q_ind=qs, u_ind=us, kd_eqs=[sp.diff(x, t) - u for x, u in zip(qs, us, strict=True)])
    _, frstar = kane.kanes_equations(bodies, [])
    return kane, frstar, qs, us


def kane_inverse_dynamics(robot: SerialRobot) -> Callable[[Any, Any, Any], np.ndarray]:
    """A numpy function (q, qd, qdd) → joint forces without gravity, from Kane's equations."""
    _, frstar, qs, us = kanes_method(robot)
    t = me.dynamicsymbols._t
    udots = [sp.diff(u, t) for u in us]
    f = sp.lambdify([*qs, *us, *udots], list(-frstar), modules="numpy", cse=True)

    def evaluate(q: Any, qd: Any, qdd: Any) -> np.ndarray:
        qa, qda, qdda = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, qd, qdd))
        n = qa.shape[1]
        cols = [qa[:, i] for i in range(n)] + [qda[:, i] for i in range(n)] + [qdda[:, i] for i in range(n)]
        out = np.stack([np.broadcast_to(np.asarray(v, dtype=float).ravel(), (qa.shape[0],)) for v in f(*cols)], axis=1)
        return out[0] if np.ndim(q) == 1 else out

    return evaluate
