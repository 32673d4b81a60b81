"""Seeded random serial chains as URDF text, for tests against Pinocchio."""

from __future__ import annotations

import numpy as np


def _vec(v: np.ndarray) -> str:
    return " ".join(f"{x:.17g}" for x in v)


def random_inertia(rng: np.random.Generator) -> np.ndarray:
    a, b = rng.uniform(0.01, 0.5, 2)
    c = rng.uniform(abs(a - b), a + b)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return q @ np.diag([a, b, c]) @ q.T


def random_urdf(
    seed: int, n_moving: int = 6, fixed: bool = True, aligned_axes: bool = False, continuous: bool = True
) -> tuple[str, list[str]]:
    """A chain of ``n_moving`` revolute/continuous/prismatic joints with fixed joints interspersed.
    ``aligned_axes`` draws joint axes from ±x, ±y, ±z (for tools that support only those).
    Returns the URDF and the moving joints' types."""
    rng = np.random.default_rng(seed)
    parts = ['<robot name="random">', '<link name="base"/>']
    types: list[str] = []
    parent = "base"
    k = 0
    while len(types) < n_moving:
        kinds = ["revolute", "continuous", "prismatic"] if continuous else ["revolute", "prismatic"]
        jtype = rng.choice(kinds) if not (fixed and rng.random() < 0.25) else "fixed"
        child = f"l{k}"
        inertia = random_inertia(rng)
        mass = rng.uniform(0.2, 3.0)
        parts.append(
            f'<link name="{child}"><inertial><origin xyz="{_vec(rng.uniform(-0.2, 0.2, 3))}" '
            f'rpy="{_vec(rng.uniform(-np.pi, np.pi, 3))}"/><mass value="{mass:.17g}"/>'
            f'<inertia ixx="{inertia[0, 0]:.17g}" ixy="{inertia[0, 1]:.17g}" ixz="{inertia[0, 2]:.17g}" '
            f'iyy="{inertia[1, 1]:.17g}" iyz="{inertia[1, 2]:.17g}" izz="{inertia[2, 2]:.17g}"/></inertial></link>'
        )
        if aligned_axes:
            axis = np.zeros(3)
            axis[rng.integers(3)] = rng.choice([-1.0, 1.0])
        else:
            axis = rng.normal(size=3)
            axis /= np.linalg.norm(axis)
        limit = '<limit lower="-3" upper="3" effort="100" velocity="10"/>' if jtype in ("revolute", "prismatic") else ""
        parts.append(
            f'<joint name="j{k}" type="{jtype}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{_vec(rng.uniform(-0.5, 0.5, 3))}" rpy="{_vec(rng.uniform(-np.pi, np.pi, 3))}"/>'
            f'<axis xyz="{_vec(axis)}"/>{limit}</joint>'
        )
        if jtype != "fixed":
            types.append(str(jtype))
        parent = child
        k += 1
    if fixed:  # a fixed tool at the tip
        parts.append(
            '<link name="tool"><inertial><origin xyz="0.05 0 0.1"/><mass value="0.7"/>'
            '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.015"/></inertial></link>'
        )
        parts.append(
            f'<joint name="tool_fix" type="fixed"><parent link="{parent}"/><child link="tool"/>'
            '<origin xyz="0.1 0.2 0.3" rpy="0.3 -0.2 0.1"/></joint>'
        )
    parts.append("</robot>")
    return "\n".join(parts), types


def pinocchio_q(model, q: np.ndarray) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Our joint angles as Pinocchio's configuration: continuous joints are (cos, sin) pairs."""
    out = []
    for k in range(1, model.njoints):
        if model.nqs[k] == 2:
            out += [np.cos(q[k - 1]), np.sin(q[k - 1])]
        else:
            out.append(q[k - 1])
    return np.array(out)
