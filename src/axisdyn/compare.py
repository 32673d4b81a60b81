"""The same moves under different motion laws: 3n (as configured), trapezoid (LSPB) and double S,
each between the same end points in the same time, through the same axis model."""

from __future__ import annotations

from typing import Any

from axisdyn.config.loader import Project
from axisdyn.trajectory.laws import double_s_in_time, trapezoid_in_time
from axisdyn.trajectory.task import Sequence

LAWS = ("3n", "trapezoid", "s-curve")


def law_sequences(seq: Sequence, accel_fraction: float, jerk_fraction: float) -> dict[str, Sequence]:
    """``seq`` and the trapezoid and double-S moves between its end points in its time."""
    tr = seq.trajectory
    q0, q1 = float(tr.knot_positions[0]), float(tr.knot_positions[-1])
    t0, duration = tr.t_start, tr.t_end - tr.t_start
    return {
        "3n": seq,
        "trapezoid": Sequence(seq.name, trapezoid_in_time(q0, q1, t0, duration, accel_fraction, name=seq.name)),
        "s-curve": Sequence(
            seq.name, double_s_in_time(q0, q1, t0, duration, accel_fraction, jerk_fraction, name=seq.name)
        ),
    }


def compare_laws(project: Project, accel_fraction: float = 1 / 3, jerk_fraction: float = 1 / 2) -> list[dict[str, Any]]:
    """Per sequence and law: peak and RMS motor torque, peak power, energy drawn and net."""
    import numpy as np

    n = project.config.output.samples_per_segment
    rows = []
    for seq in project.task.sequences:
        for law, s in law_sequences(seq, accel_fraction, jerk_fraction).items():
            res = project.axis.simulate(s.sample(n))
            summ = res.summary()
            rows.append(
                {
                    "sequence": seq.name,
                    "law": law,
                    "duration": res.duration,
                    "peak_acceleration": float(np.max(np.abs(res.motion.qdd))),
                    "peak_motor_torque": summ["peak_motor_torque"],
                    "rms_motor_torque": summ["rms_motor_torque"],
                    "peak_motor_power": summ["peak_motor_power"],
                    "energy_drawn": summ["energy_drawn"],
                    "energy": summ["energy"],
                }
            )
    return rows
