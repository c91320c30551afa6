"""Fails when the core's modules, or the Python package's, import each other in a cycle.

The core: reads every `use crate::...` and `super::` path outside `#[cfg(test)]` blocks of
`crates/emps-core/src`, maps it to the file it names, and looks for a cycle among the files. A
family's `mod.rs` declares its files and re-exports their items (`mod x;`, `pub use x::...`):
those lines are the family's table of contents, not a dependency, and are not counted; what
`mod.rs` defines itself (shared types of the family) its files may use.

The package: reads every import of `python/emps` with `ast`, wherever it stands: at the top of a
module, inside a function and under `if TYPE_CHECKING:` all count. An import inside a function
only defers its cost (matplotlib, a run's machinery) and one under TYPE_CHECKING only serves the
annotations, but both say that the module needs the other to be read or run, and a cycle through
either is as tangled for a reader as one at the top. `__init__.py` is the package's front (it
imports what `import emps` offers) and stands above every module; the compiled core `_core` is
below them all.

    python tools/module_deps.py                      # exit 1 and the cycle, or the layers
    python tools/module_deps.py --package DIR        # the package's check on another copy of it
"""

from __future__ import annotations

import argparse
import ast
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "crates" / "emps-core" / "src"
PACKAGE = ROOT / "python" / "emps"
USE = re.compile(r"\b(crate|super)((?:::\w+)+)")


def module_of(path: Path) -> tuple[str, ...]:
    rel = path.relative_to(SRC).with_suffix("")
    parts = rel.parts
    if parts[-1] in ("mod", "lib"):
        parts = parts[:-1]
    return tuple(parts)


def code_outside_tests(text: str) -> list[str]:
    lines, out, depth, skipping = text.splitlines(), [], 0, False
    for line in lines:
        if not skipping and line.strip() == "#[cfg(test)]":
            skipping, depth = True, 0
            continue
        if skipping:
            depth += line.count("{") - line.count("}")
            if depth <= 0 and "}" in line:
                skipping = False
            continue
        out.append(line.split("//")[0])
    return out


def core_edges() -> dict[str, set[str]]:
    """The core's modules (as `fluid::viscosity`) and the modules each one uses."""
    files = {module_of(p): p for p in SRC.rglob("*.rs")}
    edges: dict[tuple[str, ...], set[tuple[str, ...]]] = {m: set() for m in files}
    for mod, path in files.items():
        is_facade = path.name == "mod.rs"
        for line in code_outside_tests(path.read_text()):
            if is_facade and re.match(r"\s*(pub )?(mod \w+;|use (self::)?\w+::)", line) and "crate::" not in line:
                continue
            for root, rest in USE.findall(line):
                base = mod[:-1] if root == "super" else ()
                parts = base + tuple(rest.strip(":").split("::"))
                target = next((parts[:k] for k in range(len(parts), -1, -1) if parts[:k] in files), ())
                if target != mod and target != ():
                    edges[mod].add(target)
    name = lambda m: "::".join(m) or "lib"  # noqa: E731
    return {name(m): {name(t) for t in ts} for m, ts in edges.items()}


def package_edges(package: Path) -> dict[str, set[str]]:
    """The package's modules (by file name, `__init__` for the front) and the modules each one
    imports, wherever the import stands."""
    modules = {p.stem: p for p in package.glob("*.py")}
    edges: dict[str, set[str]] = {m: set() for m in modules}
    for mod, path in modules.items():
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            targets: list[str] = []
            if isinstance(node, ast.ImportFrom) and node.level == 1:
                if node.module:
                    targets = [node.module.split(".")[0]]
                else:  # `from . import x`: the module x, or a name of the front
                    targets = [a.name if a.name in modules else "__init__" for a in node.names if a.name != "_core"]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and (node.module or "").startswith("emps"):
                parts = node.module.split(".")
                targets = [parts[1] if len(parts) > 1 else "__init__"]
            elif isinstance(node, ast.Import):
                targets = [a.name.split(".")[1] if "." in a.name else "__init__" for a in node.names if a.name.split(".")[0] == "emps"]
            for target in targets:
                if target in modules and target != mod:
                    edges[mod].add(target)
    return edges


def cycle(edges: dict[str, set[str]]) -> list[str] | None:
    """A cycle among the modules (depth-first search), or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        stack.append(m)
        for t in sorted(edges[m]):
            if state.get(t) == 1:
                return stack[stack.index(t) :] + [t]
            if t not in state and (found := visit(t)):
                return found
        state[m] = 2
        stack.pop()
        return None

    for m in sorted(edges):
        if m not in state and (found := visit(m)):
            return found
    return None


def layers(edges: dict[str, set[str]]) -> list[list[str]]:
    """The modules by layer: each above every module it imports (the longest chain below it)."""
    depth: dict[str, int] = {}

    def level(m: str) -> int:
        if m not in depth:
            depth[m] = 1 + max((level(t) for t in edges[m]), default=-1)
        return depth[m]

    out: list[list[str]] = [[] for _ in range(1 + max((level(m) for m in edges), default=0))]
    for m in sorted(edges):
        out[depth[m]].append(m)
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description="Fail on an import cycle in the core or the Python package.")
    parser.add_argument("--package", type=Path, default=PACKAGE, help="the Python package's folder (default python/emps)")
    parser.add_argument("--layers", action="store_true", help="print the package's layers, bottom first")
    args = parser.parse_args()
    failed = False
    for what, edges in (("the core's", core_edges()), ("the package's", package_edges(args.package))):
        found = cycle(edges)
        if found:
            print(f"import cycle among {what} modules: " + " -> ".join(found))
            failed = True
        else:
            print(f"no import cycle among {what} {len(edges)} modules")
    front = sorted(m for m, ts in package_edges(args.package).items() if "__init__" in ts)
    if front:
        print(f"the package's front, __init__.py, is imported by {', '.join(front)}: import from the module that owns the name")
        failed = True
    if not failed and args.layers:
        for k, layer in enumerate(layers(package_edges(args.package))):
            print(f"  {k}: {' '.join(layer)}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
