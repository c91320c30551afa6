"""Copies a validation report (`report.md` as `emps validate` wrote it) and the plots it shows into
a folder of the documentation, keeping their relative paths, so that the copy reads as the
original: the runs' frames and series stay behind.

    python tools/publish_report.py results/validation docs/validation/full
"""

from __future__ import annotations

import re
import shutil
import sys
from pathlib import Path

IMAGE = re.compile(r"!\[[^\]]*\]\(([^)]+)\)")


def publish(source: Path, target: Path) -> list[Path]:
    """Replaces `target` with `source`'s report and its images; returns the files written."""
    report = (source / "report.md").read_text(encoding="utf-8")
    images = list(dict.fromkeys(IMAGE.findall(report)))
    missing = [i for i in images if not (source / i).is_file()]
    if missing:
        raise SystemExit(f"{source / 'report.md'} shows images that are not there: {', '.join(missing)}")
    if target.exists():
        shutil.rmtree(target)
    written = []
    for name in ["report.md", *images]:
        (target / name).parent.mkdir(parents=True, exist_ok=True)
        written.append(Path(shutil.copy2(source / name, target / name)))
    return written


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__.strip().splitlines()[-1].strip(), file=sys.stderr)
        return 2
    written = publish(Path(sys.argv[1]), Path(sys.argv[2]))
    print(f"{len(written)} files into {sys.argv[2]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
