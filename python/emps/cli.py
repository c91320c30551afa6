"""The `emps` command."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import click

from .case import DEFAULT_AMPLITUDE, load_case
from .keys import CaseError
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
@click.option("--out", "out_dir", type=click.Path(path_type=Path), default=None, help="Output folder (default: results/<case name>).")
@click.option("--quiet", is_flag=True, help="No progress bar.")
def run(case_file: Path, out_dir: Path | None, quiet: bool) -> None:
    """Run CASE_FILE (TOML) and write its frames, time series, plots and summary."""
    try:
        case = load_case(case_file)
    except CaseError as exc:
        _fail(str(exc), 2)
    out = out_dir if out_dir is not None else Path("results") / case.case.name
    _writable(out)
    from .run import run_case

    try:
        _report(case.case.name, out, lambda: run_case(case, out, progress=not quiet))
    except CaseError as exc:  # a bound only the core checks, before any step
        _fail(str(exc), 2)


@main.command()
@click.option(
    "--markdown", is_flag=True, help="The key reference as Markdown tables (docs/reference/case.md's) instead of the JSON Schema."
)
@click.option("--sweep", is_flag=True, help="The JSON Schema of a sweep file instead of a case file's.")
def schema(markdown: bool, sweep: bool) -> None:
    """Print the JSON Schema of a case file (for editors' completion of TOML), or its key reference."""
    from . import reference as generated
    from .sweepfile import SweepFile

    if markdown and sweep:
        _fail("--markdown is the case file's key reference; give one of --markdown and --sweep", 2)
    click.echo(generated.markdown() if markdown else generated.json_text(SweepFile if sweep else generated.Case), nl=False)


@main.command()
@click.argument("out_dir", type=click.Path(path_type=Path))
@click.option("--quiet", is_flag=True, help="No progress bar.")
def resume(out_dir: Path, quiet: bool) -> None:
    """Go on with the run in OUT_DIR (killed, interrupted or stopped by a full disk) from its
    last checkpoint to its end, as if it had not stopped."""
    from .checkpoint import CheckpointError
    from .run import resume_case

    try:
        saved = json.loads((out_dir / "case.json").read_text())
        name = saved["parameters"]["case"]["name"]
    except (OSError, ValueError, KeyError, TypeError):
        _fail(f"{out_dir} is not a run folder of emps (it has no readable case.json)", 2)
    from .run import run_status

    status = run_status(out_dir)
    if not quiet and status.get("status") in ("killed", "interrupted", "failed", "running"):
        click.echo(
            f"{name}: was {status['status']}"
            + (f" at step {status['step']}" if "step" in status else "")
            + "; going on from its last checkpoint",
            err=True,
        )
    try:
        _report(name, out_dir, lambda: resume_case(out_dir, progress=not quiet))
    except CheckpointError as exc:
        _fail(f"cannot resume: {exc}", 2)
    except CaseError as exc:
        _fail(f"cannot resume: {exc}", 2)


def _writable(out: Path) -> None:
    """Creates the output folder, or exits with code 2 saying why it cannot be written."""
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        _fail(f"cannot write to the output folder {out}: {exc.strerror}", 2)


def _report(name: str, out: Path, go) -> None:
    """Runs `go` (a run or a resumed run) and turns its end into a message and an exit code."""
    from .checkpoint import CheckpointError
    from .run import DiskFull, Interrupted

    try:
        summary = go()
    except Interrupted as exc:
        _fail(f"{name}: stopped by {exc}; checkpoint and frame written. Go on with: emps resume {out}", 128 + exc.signum)
    except KeyboardInterrupt:
        _fail(f"interrupted; {out}/status.json says 'failed'", 130)
    except BlowUp as exc:
        _fail(f"{name}: {exc.args[0]}. The last frame shows the state; {out}/status.json has the facts", 3)
    except DiskFull as exc:
        _fail(f"{name}: {exc}. The last checkpoint is intact: free some space, then emps resume {out}", 3)
    except (CheckpointError, CaseError):
        raise
    except Exception as exc:  # the core's errors end here, never as a traceback
        _fail(f"run failed: {exc}; {out}/status.json has the reason", 3)
    click.echo(
        f"{name}: {summary['steps']} steps, {summary['particles']} particles, "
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
    except CaseError as exc:
        _fail(str(exc), 2)
    except Exception as exc:  # the core refused the geometry: a case error, never a traceback
        _fail(f"error in case file {case_file}: {exc}", 2)
    click.echo(format_check(str(case_file), facts))


@main.command()
@click.argument("folder", type=click.Path(path_type=Path))
@click.option(
    "--out",
    "out_dir",
    type=click.Path(path_type=Path),
    default=Path("results/paper"),
    show_default=True,
    help="Output folder: one folder per case, the figures and the table.",
)
@click.option("--quick", is_flag=True, help="The short version for tests: 10 mm particles, 3 s spin-up and 3 s free.")
@click.option("--workers", type=click.IntRange(1, 1024), default=None, help="Cases (or members) run at once (default: one per core).")
@click.option(
    "--refine",
    type=click.IntRange(1, 8),
    default=1,
    show_default=True,
    help="Each case at its particle spacing over REFINE (the influence radius, collision distance and time step with it).",
)
@click.option(
    "--ensemble",
    "members",
    type=click.IntRange(2, 1000),
    default=None,
    metavar="N",
    help="N histories of each case, each its initial water moved by a seeded displacement below the resolution; "
    "the table and Fig. 2 give their median, band and spread.",
)
@click.option(
    "--seed", type=click.IntRange(0, 2**62 - 1), default=0, show_default=True, help="With --ensemble: member m has seed SEED + m."
)
@click.option(
    "--amplitude",
    type=click.FloatRange(0.0, 0.1, min_open=True),
    default=None,
    help=f"With --ensemble: the largest displacement of an initial water particle along each axis, in particle spacings "
    f"[{DEFAULT_AMPLITUDE:g}].",
)
@click.option("--scheduler", default=None, metavar="ADDRESS", help="With --ensemble: run the members on this Dask scheduler's cluster.")
@click.option("--no-shared-fs", "no_shared", is_flag=True, help="With --scheduler: the workers do not see the output folder.")
def study(
    folder: Path,
    out_dir: Path,
    quick: bool,
    workers: int | None,
    refine: int,
    members: int | None,
    seed: int,
    amplitude: float | None,
    scheduler: str | None,
    no_shared: bool,
) -> None:
    """Run the study of FOLDER: its sweep.toml if it has one (as `emps sweep`, into --out), or
    the paper's sensitivity study of its case*.toml files (Fig. 1, Fig. 2 and study.csv); with
    --ensemble N, N members of each case and their statistics."""
    if members is None:
        for name, given in (
            ("--seed", seed != 0),
            ("--amplitude", amplitude is not None),
            ("--scheduler", scheduler),
            ("--no-shared-fs", no_shared),
        ):
            if given:
                _fail(f"{name} is for an ensemble study: give --ensemble N", 2)
    if no_shared and not scheduler:
        _fail("--no-shared-fs is for a Dask cluster (--scheduler); local runs write into the output folder", 2)
    if workers and scheduler:
        _fail("--workers is for local runs; a Dask cluster has the workers it was started with", 2)
    if (folder / "sweep.toml").is_file():
        if quick or members or refine > 1:
            flag = "--quick" if quick else "--ensemble" if members else "--refine"
            _fail(f"{flag} is for the paper's study; {folder} has a sweep.toml (an [ensemble] or a spacing goes into it)", 2)
        out = out_dir if out_dir != Path("results/paper") else Path("results") / folder.name
        sweep.callback(folder / "sweep.toml", out, workers, None, False, False)
        return
    sources = sorted(folder.glob("case*.toml")) if folder.is_dir() else []
    if not sources:
        _fail(f"{folder}: no case*.toml files in this folder", 2)
    for s in sources:
        try:
            load_case(s)
        except CaseError as exc:
            _fail(str(exc), 2)
    _writable(out_dir)
    if members:
        from .study_ensemble import run_ensemble_study
        from .sweep import SweepInterrupted

        try:
            rows = run_ensemble_study(
                folder,
                out_dir,
                members,
                seed=seed,
                amplitude=amplitude or DEFAULT_AMPLITUDE,
                quick=quick,
                workers=workers,
                scheduler=scheduler,
                shared=not no_shared,
                refine=refine,
            )
        except (SweepInterrupted, KeyboardInterrupt) as exc:
            _fail(f"study interrupted{': ' + str(exc) if str(exc) else ''}; run the same command again to go on", 130)
        except (OSError, TimeoutError) as exc:
            _fail(f"study failed: {exc}" + (f" (is a Dask scheduler listening at {scheduler}?)" if scheduler else ""), 3)
        click.echo((out_dir / "study.md").read_text())
        click.echo(f"figures and tables in {out_dir} ({len(rows)} cases, {members} members each; the members' table sweep.csv)")
        return
    from .study import run_study

    try:
        rows = run_study(folder, out_dir, quick=quick, workers=workers, refine=refine)
    except KeyboardInterrupt:
        _fail("interrupted", 130)
    except Exception as exc:
        _fail(f"study failed: {exc}", 3)
    click.echo((out_dir / "study.md").read_text())
    click.echo(f"figures and table in {out_dir} ({len(rows)} cases)")


@main.command()
@click.argument("sweep_file", type=click.Path(path_type=Path))
@click.option(
    "--out",
    "out_dir",
    type=click.Path(path_type=Path),
    default=None,
    help="Output folder: the table, the plots and runs/<id>/ per run (default: results/<sweep name>).",
)
@click.option("--workers", type=click.IntRange(1, 1024), default=None, help="Runs at once on this machine (default: one per core).")
@click.option("--scheduler", default=None, metavar="ADDRESS", help="Run on the Dask cluster of this scheduler (tcp://host:8786).")
@click.option(
    "--no-shared-fs",
    "no_shared",
    is_flag=True,
    help="The Dask workers do not see the output folder: each run's outputs are sent back here.",
)
@click.option("--quiet", is_flag=True, help="No progress bar.")
def sweep(sweep_file: Path, out_dir: Path | None, workers: int | None, scheduler: str | None, no_shared: bool, quiet: bool) -> None:
    """Run the parameter sweep of SWEEP_FILE (TOML): every run once (finished runs are kept when
    run again), then the table sweep.csv and the plots."""
    from .sweepfile import load_sweep

    try:
        spec = load_sweep(sweep_file)
    except CaseError as exc:
        _fail(str(exc), 2)
    if no_shared and not scheduler:
        _fail("--no-shared-fs is for a Dask cluster (--scheduler); local runs write into the output folder", 2)
    if workers and scheduler:
        _fail("--workers is for local runs; a Dask cluster has the workers it was started with", 2)
    out = out_dir if out_dir is not None else Path("results") / spec.spec.sweep.name
    _writable(out)
    from .sweep import SweepInterrupted, run_sweep

    try:
        table = run_sweep(spec, out, workers=workers, scheduler=scheduler, shared=not no_shared, progress=not quiet)
    except SweepInterrupted as exc:
        _fail(f"sweep interrupted: {exc}; run the same command again to go on", 130)
    except KeyboardInterrupt:
        _fail("sweep interrupted", 130)
    except (OSError, TimeoutError) as exc:
        _fail(f"sweep failed: {exc}" + (f" (is a Dask scheduler listening at {scheduler}?)" if scheduler else ""), 3)
    except RuntimeError as exc:
        _fail(str(exc), 2)
    failed = [r for r in table if r["status"] != "finished"]
    for r in failed[:10]:
        click.echo(f"run {r['run']} ({', '.join(f'{k} = {r[k]}' for k in spec.parameters)}): {r['status']}: {r['reason']}", err=True)
    click.echo(
        f"{spec.spec.sweep.name}: {len(table) - len(failed)} of {len(table)} runs finished, {len(failed)} failed; "
        f"table {out / 'sweep.csv'}"
        + (f", the ensemble's {out / 'ensemble.csv'}" if spec.spec.ensemble else "")
        + f", plots {out / ('ensemble_quantities.png' if spec.spec.ensemble else 'sweep_quantities.png')}"
        + (f", {out / 'sweep_heatmap.png'}" if spec.heatmap else "")
    )
    if failed:
        sys.exit(3)


@main.command()
@click.option(
    "--quick", is_flag=True, help="The quick versions (what `make test` runs) instead of the cases at l0 and l0/2 and the full sets."
)
@click.option("--only", multiple=True, metavar="NAME", help="Only this case (a folder's name); repeat for more.")
@click.option(
    "--out",
    "out_dir",
    type=click.Path(path_type=Path),
    default=None,
    help="Report folder (default: results/validation_quick or results/validation).",
)
@click.option(
    "--cases",
    "root",
    type=click.Path(path_type=Path),
    default=Path("validation"),
    show_default=True,
    help="The folder of the validation cases (one folder each: case.toml, README.md, compare.py).",
)
@click.option("--workers", type=click.IntRange(1, 1024), default=None, help="Cases run at once (default: one per core).")
@click.option("--quiet", is_flag=True, help="No progress bar.")
def validate(quick: bool, only: tuple[str, ...], out_dir: Path | None, root: Path, workers: int | None, quiet: bool) -> None:
    """Run the validation cases, compare each with its reference and write one report (report.md
    with the plots). Exit 0 when every case passes, 1 when one fails or an error grows from l0 to
    l0/2; run it again to go on with the cases a killed validation had not finished."""
    from .validation import folders

    names = [f.name for f in folders(root)] if root.is_dir() else []
    if not names:
        _fail(f"--cases {root}: no validation cases there (folders with a compare.py); run from a clone of emps or give --cases", 2)
    unknown = [n for n in only if n not in names]
    if unknown:
        _fail(f"--only {unknown[0]}: no such validation case in {root}; the cases are {', '.join(names)}", 2)
    out = out_dir if out_dir is not None else Path("results") / ("validation_quick" if quick else "validation")
    _writable(out)
    import signal

    from .validate import growing
    from .validate import validate as run_validation

    # Ctrl-C and a kill stop the validation even where the command was started with SIGINT ignored
    # (in the background of a shell, under a test runner's worker).
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, signal.default_int_handler)

    try:
        stamps = run_validation(root, out, tuple(only), quick=quick, workers=workers, progress=not quiet)
    except KeyboardInterrupt:
        _fail(f"interrupted; run the same command again to go on with the cases not finished ({out})", 130)
    for s in stamps:
        ok = "passed" if s["passed"] else ("ERROR: " + s["error"] if "error" in s else "FAILED")
        click.echo(f"{s['case']} ({s['resolution']}): {ok}, {s['wall_s']:.0f} s")
        for c in s["checks"]:
            if not c["passed"]:
                click.echo(f"    FAIL {c['name']}: {c['value']:.4g} {c['unit']} (must be {c['sense']} {c['bound']:.4g})")
    grown = growing(stamps)
    for case, name, e1, e2 in grown:
        click.echo(f"{case}: FAIL {name}: the error grows with refinement, {e1:.4g} at l0, {e2:.4g} at l0/2")
    failed = [s for s in stamps if not s["passed"]]
    click.echo(f"{len(stamps) - len(failed)} of {len(stamps)} passed; report: {out / 'report.md'}")
    sys.exit(1 if failed or grown else 0)


if __name__ == "__main__":
    main()
