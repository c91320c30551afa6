"""The package's layering: its modules import one way (`tools/module_deps.py`, run by `make lint`,
fails on a cycle, shown here on one added to a copy of the package), every module is named in
`docs/architecture.md`, and the catalogue of output names is what the measurements and the plots
implement."""

from __future__ import annotations

import shutil
import subprocess
import sys

from conftest import ROOT
from emps.catalogue import MEASURED, PLOTTED
from emps.measure import MEASUREMENTS
from emps.plots import PLOTS

TOOL = ROOT / "tools" / "module_deps.py"
PACKAGE = ROOT / "python" / "emps"


def _check(package) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(TOOL), "--package", str(package)], capture_output=True, text=True)


def test_the_package_imports_one_way():
    r = _check(PACKAGE)
    assert r.returncode == 0, r.stdout + r.stderr


def test_the_lint_fails_on_a_cycle_inside_a_function_and_under_type_checking(tmp_path):
    """The machinery (keys.py) made to import the CLI, the top: once inside a function, once under
    TYPE_CHECKING. Each closes a cycle through every layer, and each is found."""
    for added in (
        "\n\ndef _late():\n    from .cli import main\n\n    return main\n",
        "\nfrom typing import TYPE_CHECKING\n\nif TYPE_CHECKING:\n    from .cli import main\n",
    ):
        copy = tmp_path / f"emps{len(list(tmp_path.iterdir()))}"
        shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("*.so", "__pycache__"))
        assert _check(copy).returncode == 0
        with open(copy / "keys.py", "a") as f:
            f.write(added)
        r = _check(copy)
        assert r.returncode == 1, r.stdout
        assert "import cycle among the package's modules" in r.stdout and "keys" in r.stdout and "cli" in r.stdout, r.stdout


def test_the_lint_fails_on_a_module_that_imports_the_front(tmp_path):
    copy = tmp_path / "emps"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("*.so", "__pycache__"))
    with open(copy / "cli.py", "a") as f:
        f.write("\nfrom . import __version__\n")
    r = _check(copy)
    assert r.returncode == 1 and "imported by cli" in r.stdout, r.stdout


def test_every_module_is_named_in_the_architecture_page():
    """Every module of the package and of the core has its line in docs/architecture.md."""
    text = (ROOT / "docs" / "architecture.md").read_text()
    missing = [p.name for p in sorted(PACKAGE.glob("*.py")) if f"`{p.name}`" not in text]
    src = ROOT / "crates" / "emps-core" / "src"
    for path in sorted(src.rglob("*.rs")):
        rel = path.relative_to(src).as_posix()
        name = rel if path.name != "mod.rs" else rel.removesuffix("mod.rs")
        if f"`{name}`" not in text and f"`{path.name}`" not in text:
            missing.append(rel)
    assert not missing, f"docs/architecture.md does not name: {', '.join(missing)}"


def test_the_catalogue_is_what_the_measurements_and_the_plots_implement():
    assert set(MEASUREMENTS) == set(MEASURED)
    assert set(PLOTS) == set(PLOTTED)
    assert all(where in ("tank", "channel", "any") for where, _ in MEASURED.values())
