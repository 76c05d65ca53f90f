#!/usr/bin/env python3
"""The repository stands alone: no tracked file outside the documentation refers outside the tree.

A user's clone has nothing beside it, so the build, the tests, the examples and the demo must read
only what the repository holds. This check walks every tracked file (git ls-files) except the
documentation (*.md and docs/) and reports, with file and line:

  * a relative path that climbs out of the tree: any run of "../" followed by a name, resolved
    against the file's own folder (as a model file's nk_file, a CMake path or an #include is),
    that lands outside the repository root;
  * a path into the reference folder that sits beside the development checkout (its name and
    its data/ subfolder, the patterns in FORBIDDEN) or an absolute path into the workplace.

Exit status 1 with one line per finding, 0 when the tree stands alone.
Usage: .ci/check_standalone.py [ROOT]   (default: the repository holding this script)
"""
import os
import re
import subprocess
import sys

CLIMB = re.compile(r"((?:\.\./)+)([A-Za-z0-9_.\-]+)")
# Built from pieces so that this file does not itself name the paths it forbids.
_BESIDE = "sha" + "red"
FORBIDDEN = [re.compile(p) for p in (r"\.\./" + _BESIDE + r"\b", r"\b" + _BESIDE + r"/data/",
                                     r"(?<![\w.])/" + "work" + "/")]
SKIP_SUFFIXES = (".md", ".png", ".jpg", ".lut", ".bin", ".site", ".gz")


def tracked_files(root):
    out = subprocess.run(["git", "-C", root, "ls-files", "-z"], check=True,
                         capture_output=True).stdout
    return [f for f in out.decode().split("\0") if f]


def is_documentation(path):
    return path.startswith("docs/") or path.endswith(SKIP_SUFFIXES)


def findings_in(root, rel):
    full = os.path.join(root, rel)
    try:
        with open(full, encoding="utf-8") as fh:
            lines = fh.read().splitlines()
    except (UnicodeDecodeError, IsADirectoryError, FileNotFoundError):
        return []  # binary data or a submodule: nothing to resolve
    here = os.path.dirname(full)
    found = []
    for number, line in enumerate(lines, 1):
        for pattern in FORBIDDEN:
            if pattern.search(line):
                found.append(f"{rel}:{number}: refers outside the tree ({pattern.pattern}): "
                             f"{line.strip()[:120]}")
        for match in CLIMB.finditer(line):
            target = os.path.normpath(os.path.join(here, match.group(1) + match.group(2)))
            if os.path.relpath(target, root).startswith(".."):
                found.append(f"{rel}:{number}: '{match.group(0)}' resolves outside the "
                             f"repository ({target})")
    return found


def main(argv):
    root = os.path.abspath(argv[1] if len(argv) > 1 else
                           os.path.join(os.path.dirname(__file__), ".."))
    findings = []
    for rel in tracked_files(root):
        if not is_documentation(rel):
            findings.extend(findings_in(root, rel))
    for line in findings:
        print(line)
    print(f"check_standalone: {len(findings)} reference(s) outside the tree in "
          f"{root}", file=sys.stderr)
    return 1 if findings else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
