#!/usr/bin/env python3
"""Checks that every citation inside the repository resolves (issue 20, docs as a manual).

Usage: scripts/check_doc_links.py [REPO_ROOT]   (exit 0: all resolve; 1: one line per failure)

Checked:
  - every relative Markdown link [text](target) in README.md and docs/**/*.md: the target
    file exists, and a #anchor names a heading of that file (GitHub's slug rule: lower
    case, punctuation dropped, spaces to hyphens);
  - every "NAME.md §N" / "docs page §N" citation in docs/, README.md and the code
    (C++, Python, CMake, YAML, shell): the page exists in docs/ (or the root) and has a
    heading numbered N ("## N." or "## N "), N.M matching "### N.M";
  - every docs page path named in the code: the page exists;
  - a "DESIGN.md" citation (the founding brief, outside the repository) is a failure.
"""
import os
import re
import sys

ROOT = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
CODE_DIRS = ["app", "core", "sim", "eval", "hw", "io", "tests", "scripts", "python", "bench",
             "fuzz", "cmake", "examples", "scenarios", ".ci"]
CODE_EXT = (".cpp", ".hpp", ".h", ".py", ".cmake", ".txt", ".yaml", ".yml", ".sh", ".toml")
SKIP_DIRS = {"build", ".git", "__pycache__", "node_modules", "link_fixture"}

LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
SECTION = re.compile(r"((?:docs/)?(?:history/)?[A-Za-z_][A-Za-z0-9_]*\.md) ?§ ?(\d+(?:\.\d+)?)")
PAGE = re.compile(r"\bdocs/((?:[a-z0-9_]+/)*[A-Za-z0-9_]+\.md)\b")
FENCE = re.compile(r"^(```|~~~)")


def slug(heading):
    text = heading.strip().lower()
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def headings(path):
    out = []
    in_fence = False
    with open(path, encoding="utf-8") as f:
        for line in f:
            if FENCE.match(line):
                in_fence = not in_fence
            elif not in_fence and line.startswith("#"):
                out.append(line.lstrip("#").strip())
    return out


def anchors(path):
    seen = {}
    result = set()
    for h in headings(path):
        s = slug(h)
        n = seen.get(s, 0)
        result.add(s if n == 0 else f"{s}-{n}")
        seen[s] = n + 1
    return result


def has_section(path, number):
    for h in headings(path):
        m = re.match(r"(?:§\s*)?(\d+(?:\.\d+)*)[.\s:]", h + " ")
        if m and m.group(1) == number:
            return True
    return False


def page_path(name):
    name = name[len("docs/"):] if name.startswith("docs/") else name
    for base in (os.path.join(ROOT, "docs"), ROOT):
        p = os.path.join(base, name)
        if os.path.isfile(p):
            return p
    return None


def walk(dirs, exts):
    for d in dirs:
        top = os.path.join(ROOT, d)
        if os.path.isfile(top):
            yield top
            continue
        for dirpath, dirnames, files in os.walk(top):
            dirnames[:] = [x for x in dirnames if x not in SKIP_DIRS]
            for f in files:
                if f.endswith(exts):
                    yield os.path.join(dirpath, f)


def check_markdown(path, failures):
    in_fence = False
    with open(path, encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            if FENCE.match(line):
                in_fence = not in_fence
                continue
            if in_fence:
                continue
            for target in LINK.findall(re.sub(r"`[^`]*`", "", line)):
                if re.match(r"^[a-z]+:", target):
                    continue  # http:, https:, mailto:
                file_part, _, anchor = target.partition("#")
                dest = os.path.normpath(os.path.join(os.path.dirname(path), file_part)) if file_part else path
                where = f"{os.path.relpath(path, ROOT)}:{n}"
                if not os.path.exists(dest):
                    failures.append(f"{where}: link '{target}': {os.path.relpath(dest, ROOT)} does not exist")
                elif anchor and dest.endswith(".md") and anchor not in anchors(dest):
                    failures.append(f"{where}: link '{target}': no heading '#{anchor}' in {os.path.relpath(dest, ROOT)}")


def check_citations(path, failures, code):
    with open(path, encoding="utf-8", errors="replace") as f:
        lines = f.readlines()
    for n, line in enumerate(lines, 1):
        where = f"{os.path.relpath(path, ROOT)}:{n}"
        if re.search(r"\bDESIGN\.md\b", line):
            failures.append(f"{where}: cites DESIGN.md, which is not in the repository (cite docs/design.md)")
        for name, number in SECTION.findall(line):
            if name == "DESIGN.md":
                continue
            p = page_path(name)
            if p is None:
                failures.append(f"{where}: '{name} §{number}': no such page")
            elif not has_section(p, number):
                failures.append(f"{where}: '{name} §{number}': {os.path.relpath(p, ROOT)} has no section {number}")
        if code:
            for name in PAGE.findall(line):
                if page_path(name) is None:
                    failures.append(f"{where}: 'docs/{name}': no such page")


def main():
    failures = []
    md = [os.path.join(ROOT, "README.md")] + list(walk(["docs"], (".md",)))
    for p in md:
        check_markdown(p, failures)
        check_citations(p, failures, code=True)
    for p in walk(CODE_DIRS, CODE_EXT):
        if os.path.abspath(p) == os.path.abspath(__file__):
            continue
        check_citations(p, failures, code=True)
    for f in failures:
        print(f)
    print(f"check_doc_links: {len(md)} pages and the code checked, {len(failures)} unresolved citation(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
