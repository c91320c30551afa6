"""The documentation site (`make docs`): it builds with warnings as errors (a broken link, an
unknown page, a page outside the contents, a stale generated reference all fail), its pages are
there with their generated parts, and the tutorials' commands and Python run as written."""

from __future__ import annotations

import importlib.util
import re
import shutil
import subprocess
import sys

import tomli_w
import tomllib

from conftest import ROOT
from emps import reference

DOCS = ROOT / "docs"
EMPS = [sys.executable, "-m", "emps.cli"]


def test_the_site_builds_without_a_warning_and_has_its_pages(tmp_path):
    out = tmp_path / "html"
    r = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html", str(DOCS), str(out)],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    pages = {p.relative_to(out).as_posix() for p in out.rglob("*.html")}
    for page in (
        "index.html",
        "install.html",
        "guide/running.html",
        "tutorials/first-tank.html",
        "tutorials/paper-channel.html",
        "tutorials/drop.html",
        "tutorials/sweep.html",
        "tutorials/results.html",
        "reference/case.html",
        "reference/api.html",
        "model.html",
        "validation.html",
        "validation/quick/report.html",
        "benchmark.html",
        "architecture.html",
    ):
        assert page in pages, page
    # The case-file reference is the schema's: every key of it is there.
    page = (out / "reference" / "case.html").read_text()
    for key in re.findall(r"^\| `([a-z_]+)` \|", reference.markdown(), flags=re.M):
        assert f'<code class="docutils literal notranslate"><span class="pre">{key}</span></code>' in page, key
    # The API reference is the docstrings'.
    api = (out / "reference" / "api.html").read_text()
    assert "run_until" in api and "positions" in api
    # Every page's title is its own, and every validation case has its page on the site.
    titles = {}
    for page in sorted(pages - {"genindex.html", "search.html", "py-modindex.html"}):
        title = re.search(r"<title>(.*?)</title>", (out / page).read_text()).group(1)
        assert title not in titles, f"{page} and {titles[title]} share the title {title!r}"
        titles[title] = page
    for case in (p.parent.name for p in (ROOT / "validation").glob("*/compare.py")):
        assert f"validation/cases/{case}.html" in pages, case


def _python_blocks(page: str) -> list[str]:
    return re.findall(r"```python\n(.*?)```", (DOCS / page).read_text(), flags=re.S)


def test_the_first_tank_tutorial_runs_as_written(tmp_path):
    """Its commands from a folder that holds its case file where the tutorial says, then its
    Python, which reads the run's series, reruns the case to 0.3 s and saves a figure."""
    (tmp_path / "docs" / "tutorials").mkdir(parents=True)
    shutil.copy(DOCS / "tutorials" / "first_tank.toml", tmp_path / "docs" / "tutorials")
    for args in (
        ["check", "docs/tutorials/first_tank.toml"],
        ["run", "docs/tutorials/first_tank.toml", "--out", "results/first_tank", "--quiet"],
    ):
        r = subprocess.run([*EMPS, *args], cwd=tmp_path, capture_output=True, text=True)
        assert r.returncode == 0, r.stdout + r.stderr
    (block,) = _python_blocks("tutorials/first-tank.md")
    r = subprocess.run([sys.executable, "-c", block], cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "results" / "first_tank" / "first_tank.png").stat().st_size > 10_000


def test_the_paper_channel_tutorial_s_python_reads_a_run_as_written(tmp_path):
    """Its Python, on the run folder `emps run cases/paper/case1.toml --out results/case1` writes:
    here case1 released after 0.5 s instead of 8 and ended at 1 s (the same files, a short run)."""
    data = tomllib.loads((ROOT / "cases" / "paper" / "case1.toml").read_text())
    data["case"]["end_time"] = 1.0
    data["blocks"][0]["release_time"] = 0.5
    (tmp_path / "case1.toml").write_text(tomli_w.dumps(data))
    r = subprocess.run([*EMPS, "run", "case1.toml", "--out", "results/case1", "--quiet"], cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    (block,) = _python_blocks("tutorials/paper-channel.md")
    r = subprocess.run([sys.executable, "-c", block], cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "results" / "case1" / "dx.png").stat().st_size > 10_000


#: Paths that would send a reader outside the repository: the steering folder beside it.
OUTSIDE = re.compile(r"(?<![\w/])(\.\./)*shared/(paper|validation-data|notes)\b|\.\./shared\b")
LINK = re.compile(r"\]\(([^)\s]+)\)")


def test_no_file_points_outside_the_repository():
    """The repository stands alone: no file names the steering folder's paths, and every relative
    link of a Markdown page resolves to a path inside the repository."""
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    text_files = [ROOT / f for f in files if f.endswith((".md", ".py", ".toml", ".rs", ".ipynb", ".txt", ".cfg", ".json"))]
    named = [f"{p.relative_to(ROOT)}: {m.group(0)}" for p in text_files for m in OUTSIDE.finditer(p.read_text(errors="replace"))]
    assert not named, "paths outside the repository: " + "; ".join(named)
    root = ROOT.resolve()
    leaving = []
    for p in (f for f in text_files if f.suffix == ".md"):
        for target in LINK.findall(p.read_text()):
            if re.match(r"^[a-z]+:", target) or target.startswith("#"):
                continue
            resolved = (p.parent / target.split("#")[0]).resolve()
            if root not in resolved.parents and resolved != root:
                leaving.append(f"{p.relative_to(ROOT)}: {target}")
    assert not leaving, "links that leave the repository: " + "; ".join(leaving)


def test_the_validation_page_s_table_of_checks_is_the_full_report_s():
    """docs/validation.md opens with every check of the published full report, generated from it
    (`tools/publish_report.py`, run by `make validation-report`)."""
    spec = importlib.util.spec_from_file_location("publish_report", ROOT / "tools" / "publish_report.py")
    publish = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(publish)
    page = (DOCS / "validation.md").read_text()
    report = (DOCS / "validation" / "full" / "report.md").read_text()
    assert publish.checks_table(report) in page, "docs/validation.md's table of checks is stale: make validation-report"
    # Every case has its page, and every check of the report its line.
    for case in (p.parent.name for p in (ROOT / "validation").glob("*/compare.py")):
        assert (DOCS / "validation" / "cases" / f"{case}.md").is_file(), case
        assert f"(validation/cases/{case}.md)" in page, case
