"""The `emps` command."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from .case import CaseError, load_case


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
    except Exception as exc:  # the core's errors and a full disk end here, never as a traceback
        _fail(f"run failed: {exc}; {out}/status.json has the reason", 3)
    click.echo(
        f"{case.case.name}: {summary['steps']} steps, {summary['particles']} particles, "
        f"{summary['wall_time_s']:.1f} s wall, {summary['particle_steps_per_second'] / 1e6:.2f} M particle-steps/s "
        f"on {summary['threads']} threads; outputs in {out}"
    )


if __name__ == "__main__":
    main()
