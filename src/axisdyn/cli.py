"""The ``axisdyn`` command line. Holds no physics: it builds layer-2 objects through the config
loader and calls them. Heavy modules (numpy, matplotlib) are imported inside the commands so that
``axisdyn --help`` answers at once."""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Annotated, Any

import typer

app = typer.Typer(
    name="axisdyn",
    help="Dynamic control functions of drive axes: from a motion task to the motor torque, stage by stage.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

ConfigArg = Annotated[Path, typer.Argument(help="TOML config of the axis and its task.", show_default=False)]
SetOpt = Annotated[
    list[str] | None,
    typer.Option("--set", help="Override a config value by its dotted path, e.g. guides.friction=0 (repeatable)."),
]


def _fail(lines: list[str], code: int = 2) -> None:
    for line in lines:
        typer.echo(f"error: {line}", err=True)
    raise typer.Exit(code)


def _load(config: Path, overrides: list[str] | None) -> Any:
    from axisdyn.config.loader import ConfigError, load_config

    try:
        return load_config(config, overrides or [])
    except ConfigError as exc:
        _fail(exc.problems)


def _fmt(x: float, unit: str) -> str:
    return f"{x:.6g} {unit}"


def _print_summary(project: Any, summary: dict[str, Any], out_dir: Path | None) -> None:
    import math
    import shutil

    from rich.console import Console
    from rich.table import Table

    # wide enough that no number is ever cut, also when the output is piped to a file
    console = Console(highlight=False, width=max(shutil.get_terminal_size((130, 24)).columns, 130))
    console.print(f"[bold]{project.name}[/bold]  ({project.source})")
    ax = summary["axis"]
    line = f"transmission ratio i_T = {ax['transmission_ratio_rad_per_m']:.6g} rad/m"
    if "reflected_mass_kg" in ax:
        line += f", reflected mass m_eq = {ax['reflected_mass_kg']:.6g} kg"
    console.print(line)
    for name, st in ax["stages"].items():
        fwd, back = st.get("efficiency_driving", float("nan")), st.get("efficiency_backdriven", float("nan"))
        eff = f"η = {fwd:.4f} driving, {back:.4f} back-driven"
        lock = (
            "  [red]SELF-LOCKING: the load cannot back-drive it; the motor must drive while decelerating[/red]"
            if st.get("self_locking")
            else ""
        )
        console.print(f"  {name}: {eff}{lock}")
    table = Table(title="Motor, per sequence", show_lines=False)
    for col in ("sequence", "peak torque", "RMS torque", "max speed", "energy (net)", "drawn / returned"):
        table.add_column(col, justify="right")
    for s in summary["sequences"]:
        rpm = s["max_motor_speed"] * 60 / (2 * math.pi)
        table.add_row(
            s["name"],
            _fmt(s["peak_motor_torque"], "N·m"),
            _fmt(s["rms_motor_torque"], "N·m"),
            f"{s['max_motor_speed']:.5g} rad/s ({rpm:.4g} rpm)",
            _fmt(s["energy"], "J"),
            f"{s['energy_drawn']:.4g} / {s['energy_returned']:.4g} J",
        )
    console.print(table)
    laws = Table(title="Torque laws Q_M = A·q̈ + B (eq. 33), per phase of fixed signs")
    for col in ("sequence", "phase", "A [N·m·s²/m]", "B [N·m]", "stages", "time [s]"):
        laws.add_column(col, no_wrap=col != "time [s]")
    for s in summary["sequences"]:
        for law in s["torque_law"]:
            spans = ", ".join(f"{a:g}–{b:g}" for a, b in law["intervals"])
            stages = ", ".join(f"{k} {v}" for k, v in law["stages"].items())
            laws.add_row(s["name"], law["phase"], f"{law['dynamic']:.10g}", f"{law['static']:.6g}", stages, spans)
    console.print(laws)
    if out_dir is not None:
        console.print(f"outputs written to {out_dir}/")


@app.command()
def run(
    config: ConfigArg,
    out: Annotated[Path, typer.Option("--out", help="Folder for the outputs.")] = Path("out"),
    overrides: SetOpt = None,
    no_figures: Annotated[bool, typer.Option("--no-figures", help="Skip the PNG figures.")] = False,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="Print nothing but errors.")] = False,
) -> None:
    """Compute the axis on every sequence of the task and write timeseries.csv, summary.json,
    table2.md and figures."""
    project = _load(config, overrides)
    from axisdyn.outputs import run as run_project

    try:
        result = run_project(project, out, figures=False if no_figures else None)
    except OSError as exc:
        _fail([f"--out {out}: cannot write outputs ({exc.strerror or exc})"])
    if not quiet:
        _print_summary(project, result.summary, out)


@app.command()
def check(config: ConfigArg, overrides: SetOpt = None) -> None:
    """Validate a config and print the derived constants of its chain (ratios, efficiencies, locking)."""
    import json

    project = _load(config, overrides)
    from axisdyn.outputs import _clean

    typer.echo(json.dumps(_clean(project.axis.describe()), indent=2, ensure_ascii=False))
    typer.echo(f"config OK: {len(project.task.sequences)} sequence(s)")


@app.command()
def table(config: ConfigArg, overrides: SetOpt = None) -> None:
    """Print the trajectory table (the paper's Table 2) as Markdown, exact."""
    project = _load(config, overrides)
    from axisdyn.tables import task_table

    typer.echo(task_table([s.trajectory for s in project.task.sequences], project.name))


@app.command()
def calibrate(
    config: ConfigArg,
    key: Annotated[str, typer.Option(help="Dotted config key to solve for (SI value), e.g. motor.rotor_inertia.")],
    target: Annotated[float, typer.Option(help="Wanted value of the torque-law coefficient (SI).")],
    bracket: Annotated[tuple[float, float], typer.Option(help="Search interval for the key's value (SI).")] = (
        0.0,
        1.0,
    ),
    sequence: Annotated[int, typer.Option(help="Sequence number, from 0.")] = 0,
    phase: Annotated[
        str, typer.Option(help="Phase whose law is matched: driving, backdriven, mixed, locked.")
    ] = "driving",
    coefficient: Annotated[str, typer.Option(help="dynamic (A) or static (B).")] = "dynamic",
    overrides: SetOpt = None,
) -> None:
    """Solve for one config value so that a torque-law coefficient equals a target (e.g. the paper's
    0.04719029335 N·m·s²/m)."""
    from axisdyn.config.loader import ConfigError

    if coefficient not in ("dynamic", "static"):
        _fail([f"--coefficient: must be 'dynamic' or 'static', got {coefficient!r}"])
    _load(config, overrides)  # report config errors before searching
    from axisdyn.calibrate import calibrate as solve

    try:
        c = solve(
            config,
            key,
            target,
            bracket=bracket,
            sequence=sequence,
            phase=phase,
            coefficient=coefficient,  # type: ignore[arg-type]
            overrides=overrides or [],
        )
    except ConfigError as exc:
        _fail(exc.problems)
    typer.echo(f"{c.key} = {c.value!r}")
    typer.echo(
        f"  {c.coefficient} coefficient of the {c.phase} law on sequence {c.sequence!r}: {c.achieved!r} "
        f"(target {c.target!r}, {c.evaluations} model evaluations)"
    )


def main() -> None:
    """Entry point: no traceback for anything the user can fix (set AXISDYN_DEBUG=1 to see one)."""
    try:
        app()
    except KeyboardInterrupt:
        sys.exit(130)
    except Exception as exc:  # last resort; bad input is reported by the commands with exit 2
        if os.environ.get("AXISDYN_DEBUG"):
            raise
        typer.echo(
            f"error: {type(exc).__name__}: {exc} (internal error; rerun with AXISDYN_DEBUG=1 to report it)",
            err=True,
        )
        sys.exit(1)


if __name__ == "__main__":
    main()
