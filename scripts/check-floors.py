#!/usr/bin/env python3
"""The house rule: no include runs from a lower floor up to a higher one.

The floors are the README's "Layout" table (one line per folder: floor, `src/strata/NAME`, what it
owns); this script reads them from there, so the document and the rule are one text. Every
folder under src/strata must have a floor, and every `#include "strata/X/…"` in a non-test
source of a folder on floor f must name a folder on a floor ≤ f. Tests (`*_test.cpp`) may reach
upwards: an end-to-end test of a lower layer renders through the higher ones.

Usage: check-floors.py SOURCE_DIR   (exit 0: the house holds; 1: each violation on a line)
"""
import pathlib
import re
import sys


def floors_from_readme(readme):
    floors = {}
    inside = False
    for line in readme.read_text(encoding="utf-8").splitlines():
        if line.startswith("## "):
            inside = line.strip() == "## Layout"
            continue
        m = re.match(r"\s*(\d+)\s+src/strata/(\w+)\s", line) if inside else None
        if m:
            floors[m.group(2)] = int(m.group(1))
    return floors


def main():
    root = pathlib.Path(sys.argv[1])
    floors = floors_from_readme(root / "README.md")
    problems = []
    src = root / "src" / "strata"
    folders = sorted(p.name for p in src.iterdir() if p.is_dir())
    for folder in folders:
        if folder not in floors:
            problems.append(f"README.md: Layout: src/strata/{folder} has no floor")
    for name in floors:
        if name not in folders:
            problems.append(f"README.md: Layout: src/strata/{name} does not exist")
    include = re.compile(r'#include "strata/(\w+)/')
    for path in sorted(src.rglob("*")):
        if path.suffix not in (".h", ".cpp") or path.name.endswith("_test.cpp"):
            continue
        here = path.parent.name
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            m = include.match(line)
            if not m or here not in floors or m.group(1) not in floors:
                continue
            there = m.group(1)
            if floors[there] > floors[here]:
                problems.append(f"{path.relative_to(root)}:{number}: {here}/ (floor {floors[here]})"
                                f" includes {there}/ (floor {floors[there]})")
    for p in problems:
        print(p)
    if not problems:
        print(f"check-floors: {len(folders)} folders on {len(set(floors.values()))} floors, "
              "no include runs upward")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
