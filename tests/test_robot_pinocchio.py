"""Inverse dynamics and joint reaction wrenches against Pinocchio on seeded random URDF chains."""

from __future__ import annotations

import numpy as np
import pytest

from axisdyn.robot.files import parse_urdf

from .robot_samples import pinocchio_q, random_urdf

pin = pytest.importorskip("pinocchio")


def _pin_model(urdf: str, gravity: tuple[float, float, float]):  # type: ignore[no-untyped-def]
    model = pin.buildModelFromXML(urdf)
    model.gravity.linear = np.array(gravity)
    return model, model.createData()


@pytest.mark.parametrize("seed", range(12))
@pytest.mark.parametrize("gravity", [True, False])
def test_inverse_dynamics_matches_pinocchio(seed: int, gravity: bool) -> None:
    urdf, _types = random_urdf(seed, n_moving=6)
    robot = parse_urdf(urdf)
    model, data = _pin_model(urdf, robot.gravity if gravity else (0.0, 0.0, 0.0))
    assert [model.names[k] for k in range(1, model.njoints)] == robot.joint_names
    rng = np.random.default_rng(100 + seed)
    q, qd, qdd = (rng.uniform(-2, 2, (20, 6)) for _ in range(3))
    ours = robot.inverse_dynamics(q, qd, qdd, gravity=gravity)
    for k in range(20):
        ref = pin.rnea(model, data, pinocchio_q(model, q[k]), qd[k], qdd[k])
        assert np.max(np.abs(ours[k] - ref)) <= 1e-9 * max(1.0, np.max(np.abs(ref)))


@pytest.mark.parametrize("seed", range(6))
def test_reaction_wrenches_match_pinocchio(seed: int) -> None:
    urdf, _ = random_urdf(seed + 50, n_moving=5)
    robot = parse_urdf(urdf)
    model, data = _pin_model(urdf, robot.gravity)
    rng = np.random.default_rng(seed)
    q, qd, qdd = (rng.uniform(-2, 2, 5) for _ in range(3))
    force, moment = robot.reaction_wrenches(q, qd, qdd)
    pin.rnea(model, data, pinocchio_q(model, q), qd, qdd)
    for k in range(5):
        f = data.f[k + 1]
        scale = max(1.0, np.abs(f.linear).max(), np.abs(f.angular).max())
        assert np.max(np.abs(force[k] - f.linear)) <= 1e-9 * scale
        assert np.max(np.abs(moment[k] - f.angular)) <= 1e-9 * scale


def test_mass_matrix_matches_pinocchio() -> None:
    urdf, _ = random_urdf(7, n_moving=6)
    robot = parse_urdf(urdf)
    model, data = _pin_model(urdf, robot.gravity)
    q = np.random.default_rng(3).uniform(-2, 2, 6)
    m_pin = pin.crba(model, data, pinocchio_q(model, q))
    m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
    assert np.allclose(robot.mass_matrix(q), m_pin, rtol=1e-10, atol=1e-12)


def test_blocks_of_states_join_seamlessly() -> None:
    # more states than one block (8192): the blocked evaluation equals state-by-state Pinocchio
    urdf, _ = random_urdf(11, n_moving=4)
    robot = parse_urdf(urdf)
    model, data = _pin_model(urdf, robot.gravity)
    rng = np.random.default_rng(11)
    q, qd, qdd = (rng.uniform(-2, 2, (9000, 4)) for _ in range(3))
    ours = robot.inverse_dynamics(q, qd, qdd)
    for k in (0, 8191, 8192, 8999):
        ref = pin.rnea(model, data, pinocchio_q(model, q[k]), qd[k], qdd[k])
        assert np.max(np.abs(ours[k] - ref)) <= 1e-9 * max(1.0, np.max(np.abs(ref)))
