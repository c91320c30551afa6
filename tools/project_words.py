"""Fails when a tracked file speaks of work periods or tracker numbers (the words that `WORDS`
matches): the repository's readers can look up neither. History is in `git log`; a document that
must say what changed names a commit.

    python tools/project_words.py       # exit 1 and the lines, or nothing
"""

from __future__ import annotations

import re
import subprocess
import sys

WORDS = re.compile(r"\bsessions?\b|\bissues? ?#?\d+|\bthe issue\b|\bissue's\b|\bround \d+\b", re.IGNORECASE)
#: Names that contain a listed word and mean something else.
ALLOWED = ("start_new_session", 'scope="session"')
SKIP = ("Cargo.lock",)


def main() -> int:
    files = subprocess.run(["git", "ls-files"], capture_output=True, text=True, check=True).stdout.split()
    found = []
    for name in files:
        if name in SKIP or name.endswith((".png", ".gif", ".json", ".csv")):
            continue
        try:
            text = open(name, encoding="utf-8").read()
        except (UnicodeDecodeError, FileNotFoundError):
            continue
        for n, line in enumerate(text.splitlines(), 1):
            cleaned = line
            for allowed in ALLOWED:
                cleaned = cleaned.replace(allowed, "")
            if WORDS.search(cleaned):
                found.append(f"{name}:{n}: {line.strip()[:120]}")
    for line in found:
        print(line)
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
