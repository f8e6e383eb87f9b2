#!/usr/bin/python3
"""Every reference to a section of docs/design.md names a section that exists.

    /usr/bin/python3 tests/docs/check_design_refs.py [--root DIR]

Scans every text file of the repository (git ls-files: tracked files and untracked ones that are
not ignored; without git, a walk of the folder), paper_results/ and binary files skipped, for
references to the design's sections:

- "DESIGN §N", and lists after it: "DESIGN §N, §M", "DESIGN §N and §M", ranges "DESIGN §N-§M"
  (every section of a range is checked); the word may end a line and the list start the next
  one, after a comment leader (//, #, *);
- the same after "design.md" or "design" in any case ("docs/design.md §N", "[design §N]");
- Markdown links and URLs into the design, "design.md#sN" (any other fragment must be an anchor
  the design defines); in docs/design.md itself its links to "#sN" and its bare "§N"; in
  Markdown files, a link's path to design.md must lead to docs/design.md from where the file is.

Sections are the headings of docs/design.md that carry an anchor <a id="sN"></a>. A dotted
reference (§N.M) needs an anchor sN.M of its own. The check also fails when any scanned file
points at the design outside the repository (the shared/ folder the design came from).

Exit 0 with a one-line summary when everything resolves; exit 1 with one line per problem,
"file:line: what", otherwise. Standard library only.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
from pathlib import Path

DESIGN = "docs/design.md"
SELF = "tests/docs/check_design_refs.py"  # its own examples are not references
SKIP_PREFIXES = ("paper_results/",)
SKIP_DIRS = {".git", "paper_results", "__pycache__", ".pytest_cache", "node_modules"}

# Pointers outside the repository (spelled in pieces so that this file does not match itself).
FORBIDDEN = ("shared/" + "DESIGN.md", "../" + "shared/")

# Whitespace between words: spaces, or one line break followed by an optional comment leader.
_WS = r"(?:[ \t]*(?:\r?\n[ \t]*(?:(?://+|#+|\*|--|;+)[ \t]*)?)?)"
_ITEM = r"§[ \t]?\d+(?:\.\d+)*"
_SEP = r"(?:,|&|\band\b|\bor\b|\bto\b|-|–|—)"
# "DESIGN §N", "design.md §N, §M", "design §N-§M", ...: the list is group "items".
SECTION_REF = re.compile(
    rf"(?<![A-Za-z0-9_])(?P<word>(?i:design)(?:\.md)?){_WS}(?P<items>{_ITEM}(?:{_WS}{_SEP}{_WS}{_ITEM})*)")
ITEM = re.compile(r"§[ \t]?(\d+(?:\.\d+)*)")
RANGE_SEP = re.compile(r"^\s*(?:-|–|—|to)\s*$")
# Links into the design from elsewhere, and the design's links to itself.
DESIGN_LINK = re.compile(r"(?<![A-Za-z0-9_])(?i:design)\.md#([A-Za-z0-9_.\-]+)")
SELF_LINK = re.compile(r"\]\(#([^)\s]+)\)")
# A Markdown link's target path that names the design: it must lead to docs/design.md from the file.
MD_PATH = re.compile(r"\]\((?!https?:|mailto:)([^)\s#]*(?i:design)\.md)(?:#[^)\s]*)?\)")

HEADING = re.compile(r"^#{1,6}\s+(.*?)\s*$")
ANCHOR = re.compile(r"<a\s+(?:id|name)=\"([^\"]+)\"\s*>", re.IGNORECASE)


def github_slug(text: str) -> str:
    """The anchor GitHub gives a heading: lower case, punctuation dropped, spaces to dashes."""
    text = re.sub(r"<[^>]*>", "", text)
    text = re.sub(r"[^\w\- ]", "", text.strip().lower())
    return text.replace(" ", "-")


def read_design(root: Path):
    """(section numbers, every anchor and heading slug) of docs/design.md."""
    text = (root / DESIGN).read_text(encoding="utf-8")
    sections, anchors = set(), set()
    for line in text.splitlines():
        for a in ANCHOR.findall(line):
            anchors.add(a)
        h = HEADING.match(line)
        if h:
            anchors.add(github_slug(h.group(1)))
            for a in ANCHOR.findall(line):
                m = re.fullmatch(r"s(\d+(?:\.\d+)*)", a)
                if m:
                    sections.add(m.group(1))
    return sections, anchors, text


def repository_files(root: Path) -> list[str]:
    """Relative paths: git's view of the tree when it has one, else a walk of the folder."""
    try:
        out = subprocess.run(
            ["git", "-C", str(root), "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
            check=True, capture_output=True).stdout
        inside = subprocess.run(["git", "-C", str(root), "rev-parse", "--show-toplevel"],
                                check=True, capture_output=True, text=True).stdout.strip()
        if Path(inside).resolve() == root.resolve():
            return sorted({p for p in out.decode("utf-8", "surrogateescape").split("\0") if p})
    except (OSError, subprocess.CalledProcessError):
        pass
    files = []
    for dirpath, dirnames, filenames in os.walk(root):
        rel = Path(dirpath).relative_to(root)
        dirnames[:] = sorted(d for d in dirnames
                             if d not in SKIP_DIRS and not (rel == Path(".") and d.startswith("build")))
        for f in sorted(filenames):
            files.append((rel / f).as_posix())
    return files


def text_of(path: Path) -> str | None:
    """The file as UTF-8 text, or None for a binary, unreadable or missing file."""
    try:
        if not path.is_file():
            return None
        data = path.read_bytes()
    except OSError:
        return None
    if b"\0" in data[:8192]:
        return None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return None


def line_of(text: str, offset: int) -> int:
    return text.count("\n", 0, offset) + 1


def cited_numbers(items: str):
    """(number, offset in items) for every section a list cites, ranges expanded."""
    found = [(m.group(1), m.start(), m.end()) for m in ITEM.finditer(items)]
    out = [(number, start) for number, start, _ in found]
    for (a, start, end), (b, next_start, _) in zip(found, found[1:]):
        between = items[end:next_start]
        if "\n" in between:  # drop the comment leader of the next line
            between = re.sub(r"\n[ \t]*(?://+|#+|\*|;+)?", " ", between)
        if RANGE_SEP.match(between) and "." not in a + b and int(a) < int(b):
            out += [(str(n), start) for n in range(int(a) + 1, int(b))]
    return out


def check(root: Path) -> int:
    if not (root / DESIGN).is_file():
        print(f"{DESIGN}: missing (run from the repository, or give --root)")
        return 1
    sections, anchors, _ = read_design(root)
    if not sections:
        print(f"{DESIGN}: no section anchors <a id=\"sN\"></a> in its headings")
        return 1
    known = sorted(sections, key=lambda s: [int(x) for x in s.split(".")])
    span = f"§{known[0]}–§{known[-1]}" if len(known) > 1 else f"§{known[0]}"
    problems, checked, files_with_refs = [], 0, set()
    this = Path(__file__).resolve()

    for rel in repository_files(root):
        if rel.startswith(SKIP_PREFIXES):
            continue
        path = root / rel
        if rel == SELF or path.resolve() == this:
            continue
        text = text_of(path)
        if text is None:
            continue
        for bad in FORBIDDEN:
            for m in re.finditer(re.escape(bad), text):
                problems.append((rel, line_of(text, m.start()), f"points outside the repository "
                                f"(\"{bad}\"); cite {DESIGN} instead"))
        for m in SECTION_REF.finditer(text):
            for number, at in cited_numbers(m.group("items")):
                checked += 1
                files_with_refs.add(rel)
                if number not in sections:
                    line = line_of(text, m.start("items") + at)
                    problems.append((rel, line, f"\"{m.group('word')} §{number}\" names no section of "
                                    f"{DESIGN} (it has {span})"))
        if rel.endswith((".md", ".markdown")):
            for m in MD_PATH.finditer(text):
                target = os.path.normpath(os.path.join(os.path.dirname(rel), m.group(1)))
                if Path(target).as_posix() != DESIGN:
                    problems.append((rel, line_of(text, m.start()), f"link \"{m.group(1)}\" leads to "
                                    f"{Path(target).as_posix()}, not {DESIGN}"))
        if rel == DESIGN:  # the design's own bare "§N" (the paper's sections are roman: §IV-B)
            for m in re.finditer(r"(?<![\w.])§(\d+(?:\.\d+)*)", text):
                checked += 1
                if m.group(1) not in sections:
                    problems.append((rel, line_of(text, m.start()), f"\"§{m.group(1)}\" names no section of "
                                    f"{DESIGN} (it has {span})"))
        links = [(m, m.group(1)) for m in DESIGN_LINK.finditer(text)]
        if rel == DESIGN:
            links += [(m, m.group(1)) for m in SELF_LINK.finditer(text)]
        for m, fragment in links:
            checked += 1
            files_with_refs.add(rel)
            s = re.fullmatch(r"s(\d+(?:\.\d+)*)", fragment)
            if (s and s.group(1) not in sections) or (not s and fragment not in anchors):
                problems.append((rel, line_of(text, m.start()), f"link \"#{fragment}\" names no "
                                f"{'section' if s else 'anchor'} of {DESIGN} (it has {span})"))

    if problems:
        unique = sorted(set(problems), key=lambda p: (p[0], p[1], problems.index(p)))
        for rel, line, what in unique:
            print(f"{rel}:{line}: {what}")
        print(f"check_design_refs: {len(unique)} problem(s); {checked} references checked", file=sys.stderr)
        return 1
    print(f"check_design_refs: {checked} references to {DESIGN} sections ({span}) in "
          f"{len(files_with_refs)} files resolve; nothing points outside the repository")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--root", type=Path, default=Path(__file__).resolve().parents[2],
                    help="the repository (default: two folders above this script)")
    args = ap.parse_args(argv)
    return check(args.root.resolve())


if __name__ == "__main__":
    sys.exit(main())
