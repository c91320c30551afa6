"""`emps validate`: the validation cases (one folder each, `validation/<case>/`, see
`emps.validation`) run in parallel processes, each compared with its reference, and gathered into
one report, `report.md` beside their plots.

A run of a case is a *task*: the case's quick version (`--quick`, what `make test` runs), or the
case at its spacing, at half of it and, for the folders that have one, its full set of runs. Each
task writes into its own folder, its `validated.json` last: a task whose folder has one from the
same build (the installed package's files, its core included) and the same case files is kept
when the command is run again, so a killed validation goes on with the tasks it had not finished.
"""

from __future__ import annotations

import hashlib
import math
import os
import platform
import time
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from datetime import datetime, timezone
from multiprocessing import active_children, get_context
from pathlib import Path

from . import _core
from .output import atomic_write_text, write_json
from .validation import folders, load
from .version import __version__

#: What a task runs, as `compare.run` takes it: the quick version, the case at l0 / refinement, or
#: the full set (`compare.FULL`) at l0.
QUICK, FULL_SET = "quick", "full"


@dataclass(frozen=True)
class Task:
    folder: Path
    #: `QUICK`, a refinement (1: the case's spacing, 2: half of it), or `FULL_SET`.
    resolution: str | int

    @property
    def name(self) -> str:
        """The task's folder under the output folder (those of `tests/test_validation.py`)."""
        case = self.folder.name
        return {QUICK: f"{case}_quick", 1: case, FULL_SET: f"{case}_full"}.get(self.resolution, f"{case}_l0_over_{self.resolution}")

    @property
    def label(self) -> str:
        return {QUICK: "quick version", 1: "l0", FULL_SET: "full set at l0"}.get(self.resolution, f"l0/{self.resolution}")


def tasks(root: Path, only: tuple[str, ...], quick: bool) -> list[Task]:
    """The tasks of the cases under `root` named in `only` (all if empty): each case's quick
    version, or its case at l0 (where its quick version differs), at l0/2 and its full set."""
    chosen = [f for f in folders(root) if not only or f.name in only]
    if quick:
        return [Task(f, QUICK) for f in chosen]
    found = []
    for f in chosen:
        found += [Task(f, 1), Task(f, 2)] + ([Task(f, FULL_SET)] if hasattr(load(f), "FULL") else [])
    return found


def digest(folder: Path) -> str:
    """A digest of the files under `folder` (their names and bytes; compiled bytecode aside)."""
    h = hashlib.sha256()
    for path in sorted(p for p in folder.rglob("*") if p.is_file() and "__pycache__" not in p.parts):
        h.update(str(path.relative_to(folder)).encode() + b"\0" + path.read_bytes())
    return h.hexdigest()


def build_digest() -> str:
    """The build a result comes from: a digest of the installed package, its core included (the
    commit alone does not change with an uncommitted edit)."""
    return digest(Path(__file__).parent)


def finished(task: Task, out: Path) -> dict | None:
    """The stamp of a task finished before in `out` with this build and these case files."""
    import json

    try:
        stamp = json.loads((out / task.name / "validated.json").read_text())
    except (OSError, ValueError):
        return None
    same = stamp.get("build") == build_digest() and stamp.get("inputs") == digest(task.folder)
    return stamp if same else None


def run_task(task: Task, out: Path) -> dict:
    """Runs one task into `out / task.name` (in a worker process) and writes its stamp."""
    os.environ["RAYON_NUM_THREADS"] = "1"
    folder = out / task.name
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "validated.json").unlink(missing_ok=True)
    started = time.perf_counter()
    stamp = {"case": task.folder.name, "task": task.name, "resolution": task.label, "git_commit": _core.GIT_COMMIT}
    stamp.update(build=build_digest(), inputs=digest(task.folder))
    try:
        module = load(task.folder)
        if task.resolution == FULL_SET:
            report = module.run(folder, 1, module.FULL)
        else:
            report = module.run(folder, 1 if task.resolution == QUICK else task.resolution, quick=task.resolution == QUICK)
        stamp["passed"] = report.passed
        stamp["checks"] = [c.record() for c in report.checks]
        stamp["files"] = [str(p.relative_to(out)) for p in report.files if p.suffix == ".png"]
    except Exception as exc:  # a case that cannot run is a failed case, and the others go on
        stamp.update(passed=False, checks=[], files=[], error=f"{type(exc).__name__}: {exc}", traceback=traceback.format_exc())
    stamp["wall_s"] = time.perf_counter() - started
    write_json(folder / "validated.json", stamp)
    return stamp


def validate(
    root: Path, out: Path, only: tuple[str, ...] = (), quick: bool = False, workers: int | None = None, progress: bool = True
) -> list[dict]:
    """Runs the tasks not finished before, writes `out/report.md` and returns every task's stamp
    in the order of `tasks`."""
    from tqdm import tqdm

    todo = tasks(root, only, quick)
    out.mkdir(parents=True, exist_ok=True)
    stamps = {t.name: finished(t, out) for t in todo}
    pending = [t for t in todo if stamps[t.name] is None]
    started = time.perf_counter()
    bar = tqdm(total=len(todo), initial=len(todo) - len(pending), desc="validation cases", unit="case", disable=not progress)
    if pending:
        pool = ProcessPoolExecutor(max_workers=workers or os.cpu_count() or 1, mp_context=get_context("spawn"))
        try:
            running = {pool.submit(run_task, t, out): t for t in pending}
            for done in as_completed(running):
                stamp = done.result()
                stamps[running[done].name] = stamp
                bar.set_postfix_str(f"{stamp['task']}: {'passed' if stamp['passed'] else 'FAILED'}")
                bar.update()
        except KeyboardInterrupt:  # Ctrl-C: the cases running stop, their stamps unwritten, and no other starts
            for child in active_children():
                child.terminate()
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        pool.shutdown()
    bar.close()
    ordered = [stamps[t.name] for t in todo]
    atomic_write_text(out / "report.md", report_markdown(ordered, root, quick, time.perf_counter() - started))
    return ordered


def _number(value: float) -> str:
    return f"{value:.4g}" if math.isfinite(value) else str(value)


def _check_row(c: dict) -> str:
    if c["unit"] == "yes/no":
        value, bound = ("yes" if c["value"] > 0.5 else "no"), "yes"
    else:
        value, bound = f"{_number(c['value'])} {c['unit']}".strip(), f"{c['sense']} {_number(c['bound'])}"
    return f"| {c['name']} | {value} | {bound} | {'pass' if c['passed'] else '**FAIL**'} |"


def orders(at_l0: dict, at_half: dict) -> list[tuple[str, float, float, float]]:
    """The checks measured at l0 and at l0/2 that bound an error from above: (name, e(l0),
    e(l0/2), the observed order log2(e(l0) / e(l0/2))), negative where the error grows."""
    found = []
    half = {c["name"]: c for c in at_half["checks"]}
    for c in at_l0["checks"]:
        d = half.get(c["name"])
        if d is None or c["sense"] != "<" or c["unit"] == "yes/no" or not (c["value"] > 0 and d["value"] > 0):
            continue
        found.append((c["name"], c["value"], d["value"], math.log2(c["value"] / d["value"])))
    return found


def growing(stamps: list[dict]) -> list[tuple[str, str, float, float]]:
    """(case, check, e(l0), e(l0/2)) of every error that grows from l0 to l0/2: a case whose error
    grows with refinement fails, whether or not each run keeps its bounds."""
    found = []
    for case in dict.fromkeys(s["case"] for s in stamps):
        at = {s["resolution"]: s for s in stamps if s["case"] == case}
        if "l0" in at and "l0/2" in at:
            found += [(case, name, e1, e2) for name, e1, e2, order in orders(at["l0"], at["l0/2"]) if order < 0]
    return found


def convergence_rows(at_l0: dict, at_half: dict) -> list[str]:
    """The rows of a case's convergence table: each error at l0 and l0/2 and its observed order,
    failed where it grows with refinement."""
    return [
        f"| {name} | {_number(e1)} | {_number(e2)} | {order:.2f} | {'**FAIL**: grows with refinement' if order < 0 else 'pass'} |"
        for name, e1, e2, order in orders(at_l0, at_half)
    ]


def report_markdown(stamps: list[dict], root: Path, quick: bool, wall_s: float) -> str:
    """The report: the build, the machine, a table of every task and, per case, its checks at
    each resolution with their bounds, its plots, and the errors' observed order."""
    passed = sum(s["passed"] for s in stamps)
    runs = "the quick versions" if quick else "the cases at l0 and l0/2 and the full sets"
    lines = [
        f"# Validation report: {'the quick versions' if quick else 'every case at l0 and l0/2'}, build {_core.GIT_COMMIT[:7]}",
        "",
        f"emps {__version__}, build {_core.GIT_COMMIT}; {runs} of the cases in `{root}`;"
        f" written {datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC.",
        f"Machine: {platform.node()}, {platform.platform()}, {os.cpu_count()} cores, Python {platform.python_version()}; each case on one"
        f" thread; this command's wall time {wall_s:.0f} s (tasks kept from an earlier run not counted).",
        "",
        f"**{passed} of {len(stamps)} passed.** Each bound's reason is in the case's README and `compare.py`.",
        "",
        *(
            [
                f"**{len(grown)} {'error grows' if len(grown) == 1 else 'errors grow'} from l0 to l0/2** "
                "(each case's convergence table): " + ", ".join(dict.fromkeys(case for case, *_ in grown)) + ".",
                "",
            ]
            if (grown := growing(stamps))
            else []
        ),
        "| case | run | result | checks passed | wall time (s) |",
        "| --- | --- | --- | --- | --- |",
    ]
    for s in stamps:
        ok = sum(c["passed"] for c in s["checks"])
        result = "pass" if s["passed"] else ("**ERROR**" if "error" in s else "**FAIL**")
        lines.append(f"| [{s['case']}](#{s['case']}) | {s['resolution']} | {result} | {ok} / {len(s['checks'])} | {s['wall_s']:.0f} |")
    for case in dict.fromkeys(s["case"] for s in stamps):
        readme = root / case / "README.md"
        title = readme.read_text(encoding="utf-8").splitlines()[0].lstrip("# ") if readme.is_file() else case
        lines += ["", f"## {case}", "", f"{title} (`{root / case}`).", ""]
        runs = [s for s in stamps if s["case"] == case]
        for s in runs:
            lines += [f"### {s['resolution']}", ""]
            if "error" in s:
                lines += ["It did not run:", "", "```", s["error"], "```", ""]
            lines += ["| check | value | bound | result |", "| --- | --- | --- | --- |", *map(_check_row, s["checks"]), ""]
            lines += [f"![{s['task']}]({f})" for f in s["files"]] + [""]
        at = {s["resolution"]: s for s in runs}
        if "l0" in at and "l0/2" in at:
            rows = convergence_rows(at["l0"], at["l0/2"])
            if rows:
                lines += [
                    "### Convergence",
                    "",
                    "| check | l0 | l0/2 | observed order | result |",
                    "| --- | --- | --- | --- | --- |",
                    *rows,
                    "",
                ]
    return "\n".join(lines).rstrip() + "\n"
