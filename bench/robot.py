"""Benchmark: robot inverse dynamics and symbolic derivation, against Pinocchio and SymPy, same run.

  1. axisdyn's batch ``inverse_dynamics`` on N states of a seeded random 6-joint chain, against
     Pinocchio's ``rnea`` called once per state from Python (goal: ≥ 10× faster), and against
     Robotics Toolbox for Python's trajectory ``rne`` when it is installed (goal: ≥ 2×);
  2. the time to derive and compile the symbolic Gibbs–Appell equations of the same chain, against
     SymPy's KanesMethod (derive + lambdify) on the same chain (goal: not slower).

Run:  python bench/robot.py [--states N] [--joints n] [--skip-symbolic]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import best_of as timed


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--states", type=int, default=100_000)
    ap.add_argument("--joints", type=int, default=6)
    ap.add_argument("--skip-symbolic", action="store_true")
    ap.add_argument("--kane-timeout", type=float, default=600.0, help="give up on KanesMethod after this many s")
    args = ap.parse_args()

    from tests.robot_samples import pinocchio_q, random_urdf

    from axisdyn.robot.files import parse_urdf

    urdf, _ = random_urdf(3, n_moving=args.joints, fixed=False)
    robot = parse_urdf(urdf)
    rng = np.random.default_rng(0)
    n = args.states
    q, qd, qdd = (rng.uniform(-2, 2, (n, robot.dof)) for _ in range(3))
    ours = timed(lambda: robot.inverse_dynamics(q, qd, qdd))
    print(f"chain: {robot.dof} joints, {n:,} states")
    print(f"axisdyn inverse_dynamics (batch)   : {ours * 1e9 / n:9.1f} ns/state")

    try:
        import pinocchio as pin
    except ImportError:
        print("pinocchio not installed: pip install pin")
    else:
        model = pin.buildModelFromXML(urdf)
        model.gravity.linear = np.array(robot.gravity)
        data = model.createData()
        m = min(n, 20_000)
        qp = np.array([pinocchio_q(model, q[k]) for k in range(m)])  # converted before timing

        def loop() -> None:
            for k in range(m):
                pin.rnea(model, data, qp[k], qd[k], qdd[k])

        ref = timed(loop) / m * n
        check = np.array([pin.rnea(model, data, qp[k], qd[k], qdd[k]) for k in range(100)])
        err = np.max(np.abs(check - robot.inverse_dynamics(q[:100], qd[:100], qdd[:100])))
        print(
            f"Pinocchio rnea, per state in Python : {ref * 1e9 / n:9.1f} ns/state   "
            f"axisdyn is {ref / ours:5.1f}× faster "
            f"(goal ≥ 10×; max |Δτ| = {err:.1e})"
        )
        native = timed(lambda: pin.rnea(model, data, qp[0], qd[0], qdd[0]), repeat=1000)
        print(f"  (one rnea call itself: {native * 1e9:.0f} ns — the per-state cost is the Python call overhead)")

    _compare_rtb(urdf, robot, q, qd, qdd, ours)

    if args.skip_symbolic:
        return
    from axisdyn.robot.symbolic import derive

    t0 = time.perf_counter()
    f_ga = derive(robot, expand=False).compile()
    t_ga = time.perf_counter() - t0
    print(f"derive + compile, Gibbs–Appell     : {t_ga:8.2f} s", flush=True)
    t_kane, diff = _kane_in_subprocess(urdf, q[:50], qd[:50], qdd[:50], args.kane_timeout)
    if t_kane is None:
        print(
            f"derive + compile, SymPy KanesMethod : > {args.kane_timeout:.0f} s (stopped)   ratio > "
            f"{args.kane_timeout / t_ga:5.1f}× (goal ≥ 1×)"
        )
    else:
        ref = np.asarray(diff)
        err = np.max(np.abs(f_ga(q[:50], qd[:50], qdd[:50], gravity=False) - ref))
        print(
            f"derive + compile, SymPy KanesMethod : {t_kane:8.2f} s   ratio {t_kane / t_ga:5.1f}× (goal ≥ 1×; "
            f"max |Δτ| = {err:.1e})"
        )
    t_eval = timed(lambda: f_ga(q, qd, qdd))
    print(f"compiled symbolic, batch            : {t_eval * 1e9 / n:9.1f} ns/state")


def _compare_rtb(urdf: str, robot, q, qd, qdd, ours: float) -> None:  # type: ignore[no-untyped-def]
    """Robotics Toolbox for Python's trajectory rne on the same URDF, when it is installed."""
    import tempfile
    import warnings

    try:
        import roboticstoolbox as rtb
    except Exception:
        print("Robotics Toolbox for Python: not installed (pip install roboticstoolbox-python); comparison skipped")
        return
    n = q.shape[0]
    with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as fh:
        fh.write(urdf)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rb = rtb.Robot.URDF(fh.name)
    m = min(n, 500)
    g = np.array(robot.gravity)
    t_rtb = timed(lambda: rb.rne(q[:m], qd[:m], qdd[:m], gravity=g), repeat=1) / m * n
    diff = np.max(
        np.abs(rb.rne(q[:20], qd[:20], qdd[:20], gravity=g) - robot.inverse_dynamics(q[:20], qd[:20], qdd[:20]))
    )
    print(
        f"RTB rne, one trajectory call        : {t_rtb * 1e9 / n:9.1f} ns/state   "
        f"axisdyn is {t_rtb / ours:5.0f}× faster (goal ≥ 2×)"
    )
    print(
        f"  but max |Δτ| = {diff:.3g} N·m: RTB's URDF import does not model this chain as Pinocchio and axisdyn do "
        "(they agree to 1e-13), so this is a timing only"
    )


def _kane_worker(urdf: str, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, out) -> None:  # type: ignore[no-untyped-def]
    from axisdyn.robot.files import parse_urdf
    from axisdyn.robot.kane import kane_inverse_dynamics

    t0 = time.perf_counter()
    f = kane_inverse_dynamics(parse_urdf(urdf))
    elapsed = time.perf_counter() - t0
    out.put((elapsed, f(q, qd, qdd).tolist()))


def _kane_in_subprocess(urdf: str, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, timeout: float):  # type: ignore[no-untyped-def]
    """KanesMethod on the same chain in a child process, so that a slow derivation can be stopped."""
    import multiprocessing as mp

    ctx = mp.get_context("fork")
    out = ctx.Queue()
    proc = ctx.Process(target=_kane_worker, args=(urdf, q, qd, qdd, out))
    proc.start()
    proc.join(timeout)
    if proc.is_alive():
        proc.terminate()
        proc.join()
        return None, None
    return out.get()


if __name__ == "__main__":
    main()
