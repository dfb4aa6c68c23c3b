#!/usr/bin/env python3
"""Checks that lib/ keeps its layers (docs/architecture.md) and its public/internal split.

  tools/check_layering.py [ROOT]

Rules, each violation printed as FILE:LINE: what is wrong; exit status 1 when there is one:
  1. A file of lib/<module>/ includes "perchland/<other>/..." only for a module below it.
  2. A public header (not under an internal/ folder) includes no internal header: the
     internal folders are not installed, so such a header would not compile for a user.
  3. A module includes no other module's internal/ headers: a module's internals are its own
     (lib/internal/, the shared helpers, is every module's).
  4. apps/ and bench/ use the public API only.
"""
import pathlib
import re
import sys

# Each module and the modules it may include; lib/internal holds generic helpers (options
# checks, ParallelFor) that every module may use.
BELOW = {
    "internal": set(),
    "model": {"internal"},
    "problem": {"model", "internal"},
    "ocp": {"problem", "model", "internal"},
    "generation": {"ocp", "problem", "model", "internal"},
    "tracking": {"generation", "ocp", "problem", "model", "internal"},
    "studies": {"generation", "tracking", "ocp", "problem", "model", "internal"},
    "io": {"studies", "generation", "tracking", "ocp", "problem", "model", "internal"},
}
INCLUDE = re.compile(r'^\s*#\s*include\s+"perchland/([a-z_]+)/([^"]+)"')


def includes(path):
    for number, line in enumerate(path.read_text().splitlines(), 1):
        m = INCLUDE.match(line)
        if m:
            yield number, m.group(1), m.group(1) + "/" + m.group(2)


def main(root):
    lib = root / "lib"
    problems = []
    for path in sorted(lib.rglob("*")):
        if path.suffix not in (".h", ".cc"):
            continue
        rel = path.relative_to(lib)
        module = rel.parts[0]
        if module not in BELOW:
            problems.append(f"{path}:1: module '{module}' is not in tools/check_layering.py")
            continue
        public_header = path.suffix == ".h" and "internal" not in rel.parts
        for number, target, header in includes(path):
            if target not in BELOW:
                problems.append(f"{path}:{number}: includes an unknown module: {header}")
            elif target != module and target not in BELOW[module]:
                problems.append(
                    f"{path}:{number}: {module} may not include {header} "
                    f"({target} is not below {module})")
            if public_header and "/internal/" in "/" + header:
                problems.append(
                    f"{path}:{number}: public header includes the internal {header}")
            if (target != module and target != "internal" and
                    "/internal/" in "/" + header):
                problems.append(
                    f"{path}:{number}: {module} includes {target}'s internal {header}")
    for folder in ("apps", "bench"):
        for path in sorted((root / folder).rglob("*")):
            if path.suffix not in (".h", ".cc"):
                continue
            for number, _, header in includes(path):
                if "/internal/" in "/" + header:
                    problems.append(f"{path}:{number}: {folder}/ uses the internal {header}")
    for p in problems:
        print(p)
    if problems:
        print(f"{len(problems)} layering problem(s)")
        return 1
    print("layering: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main(pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()))
