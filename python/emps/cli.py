"""The `emps` command."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from .case import CaseError, load_case
from .simulation import BlowUp


def _fail(message: str, code: int) -> None:
    click.echo(f"emps: {message}", err=True)
    sys.exit(code)


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="emps")
def main() -> None:
    """emps: explicit MPS particle simulation for river engineering."""


@main.command()
@click.argument("case_file", type=click.Path(path_type=Path))
@click.option("--out", "out_dir", type=click.Path(path_type=Path), default=None,
              help="Output folder (default: results/<case name>).")
@click.option("--quiet", is_flag=True, help="No progress bar.")
def run(case_file: Path, out_dir: Path | None, quiet: bool) -> None:
    """Run CASE_FILE (TOML) and write its frames, time series, plots and summary."""
    try:
        case = load_case(case_file)
    except CaseError as exc:
        _fail(str(exc), 2)
    out = out_dir if out_dir is not None else Path("results") / case.case.name
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        _fail(f"cannot write to the output folder {out}: {exc.strerror}", 2)
    from .run import run_case

    try:
        summary = run_case(case, out, progress=not quiet)
    except KeyboardInterrupt:
        _fail(f"interrupted; {out}/status.json says 'killed'", 130)
    except BlowUp as exc:
        _fail(f"{case.case.name}: {exc.args[0]}. The last frame shows the state; {out}/status.json has the facts", 3)
    except Exception as exc:  # the core's errors and a full disk end here, never as a traceback
        _fail(f"run failed: {exc}; {out}/status.json has the reason", 3)
    click.echo(
        f"{case.case.name}: {summary['steps']} steps, {summary['particles']} particles, "
        f"{summary['wall_time_s']:.1f} s wall, {summary['particle_steps_per_second'] / 1e6:.2f} M particle-steps/s "
        f"on {summary['threads']} threads; outputs in {out}"
    )


@main.command()
@click.argument("case_file", type=click.Path(path_type=Path))
def check(case_file: Path) -> None:
    """Validate CASE_FILE without running it: its particles, steps, Courant numbers, outputs and
    an estimate of its run time (a few steps are run to measure it)."""
    try:
        case = load_case(case_file)
    except CaseError as exc:
        _fail(str(exc), 2)
    from .check import check_case, format_check

    try:
        facts = check_case(case)
    except Exception as exc:  # the core refused the geometry: a case error, never a traceback
        _fail(f"error in case file {case_file}: {exc}", 2)
    click.echo(format_check(str(case_file), facts))


@main.command()
@click.argument("folder", type=click.Path(path_type=Path))
@click.option("--out", "out_dir", type=click.Path(path_type=Path), default=Path("results/paper"), show_default=True,
              help="Output folder: one folder per case, the figures and the table.")
@click.option("--quick", is_flag=True, help="The short version for tests: 10 mm particles, 3 s spin-up and 3 s free.")
@click.option("--workers", type=click.IntRange(1, 64), default=None, help="Cases run at once (default: one per core).")
def study(folder: Path, out_dir: Path, quick: bool, workers: int | None) -> None:
    """Run the sensitivity study of FOLDER (its case*.toml files) and write Fig. 1, Fig. 2 and study.csv."""
    sources = sorted(folder.glob("case*.toml")) if folder.is_dir() else []
    if not sources:
        _fail(f"{folder}: no case*.toml files in this folder", 2)
    for s in sources:
        try:
            load_case(s)
        except CaseError as exc:
            _fail(str(exc), 2)
    from .study import run_study

    try:
        rows = run_study(folder, out_dir, quick=quick, workers=workers)
    except KeyboardInterrupt:
        _fail("interrupted", 130)
    except Exception as exc:
        _fail(f"study failed: {exc}", 3)
    click.echo((out_dir / "study.md").read_text())
    click.echo(f"figures and table in {out_dir} ({len(rows)} cases)")


if __name__ == "__main__":
    main()
