#!/usr/bin/env python3
"""Checks the documentation. Run from anywhere: python3 .ci/check_docs.py

Fails (exit 1) when:
  * README.md has more than 200 lines (as `wc -l` counts them);
  * a relative Markdown link in README.md, ARCHITECTURE.md (if present),
    docs/*.md or benches/README.md does not resolve to a file or directory in
    the repository, or its #anchor to a heading of the target (GitHub's slug
    rules, duplicates numbered -1, -2, ...);
  * one of those files, or any file under src/, names a tracker's ticket (the
    word matched by TRACKER_WORD below); the hits are printed.

Warns only, without failing, about figures with units (`12.3 ms`, `2.4 µs`,
`1.2×`, `10°`) that appear in more than one of the Markdown files, so that
a figure stated twice can be found.

Python 3 standard library only.
"""

import re
import sys
import unicodedata
from pathlib import Path
from urllib.parse import unquote

ROOT = Path(__file__).resolve().parent.parent
README_MAX_LINES = 200

# The word is split so that this file does not spell it out whole.
TRACKER_WORD = re.compile(r"\biss" r"ues?\b", re.IGNORECASE)

FENCE = re.compile(r"^ {0,3}(`{3,}|~{3,})")
ATX = re.compile(r"^ {0,3}(#{1,6})(?:[ \t]+(.*?))?(?:[ \t]+#+)?[ \t]*$")
SETEXT = re.compile(r"^ {0,3}(=+|-+)[ \t]*$")
CODE_SPAN = re.compile(r"(`+)(.+?)\1", re.DOTALL)
INLINE_LINK = re.compile(
    r"(!?)\[((?:[^\[\]]|\[[^\[\]]*\])*)\]"  # [text], one level of nested brackets
    r"\(\s*(<[^>]*>|(?:[^\s()]|\([^\s()]*\))*)"  # (destination
    r"(?:\s+(?:\"[^\"]*\"|'[^']*'|\([^)]*\)))?\s*\)"  # optional "title")
)
REFERENCE_DEF = re.compile(r"^ {0,3}\[([^\]]+)\]:\s*(<[^>]*>|\S+)")
HTML_ANCHOR = re.compile(r"<a\s[^>]*\b(?:name|id)\s*=\s*[\"']([^\"']+)[\"']", re.IGNORECASE)
SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*:|^//")
LINE_ANCHOR = re.compile(r"^L\d+(?:C\d+)?(?:-L\d+(?:C\d+)?)?$")

SPACES = "[ \u00a0\u2009\u202f]?"
UNITS = [
    "km³/s²", "km/s", "rev/day", "Mbit/s", "KiB/s", "CPU-s",
    "MiB", "KiB", "GiB", "MB", "GB", "kB", "KB",
    "MHz", "GHz", "kHz", "Hz",
    "ms", "µs", "μs", "ns", "min", "s", "h",
    "km", "mm", "cm", "m",
    "°", "%", "×",
]
SYMBOLS = ("°", "%", "×")
FIGURE = re.compile(
    r"(?<![\w.])(\d[\d,]*(?:\.\d+)?(?:e[-−+]?\d+)?)"
    + SPACES
    + "((?:"
    + "|".join(re.escape(u) for u in sorted(set(UNITS) - set(SYMBOLS), key=len, reverse=True))
    + r")(?![A-Za-z0-9/])|["
    + "".join(SYMBOLS)
    + "])"
)


def markdown_files():
    files = [ROOT / "README.md"]
    if (ROOT / "ARCHITECTURE.md").is_file():
        files.append(ROOT / "ARCHITECTURE.md")
    files += sorted((ROOT / "docs").glob("*.md"))
    if (ROOT / "benches" / "README.md").is_file():
        files.append(ROOT / "benches" / "README.md")
    return [f for f in files if f.is_file()]


def rel(path):
    return path.relative_to(ROOT).as_posix()


def prose_lines(text):
    """(line number, line) outside fenced code blocks."""
    fence = None
    for number, line in enumerate(text.splitlines(), 1):
        match = FENCE.match(line)
        if fence is None:
            if match:
                fence = match.group(1)
                continue
            yield number, line
        elif match and match.group(1)[0] == fence[0] and len(match.group(1)) >= len(fence) \
                and not line.strip()[len(match.group(1)):].strip():
            fence = None


def without_code_spans(line, keep_content=False):
    return CODE_SPAN.sub(lambda m: m.group(2).strip() if keep_content else "CODE", line)


def heading_text(raw):
    """The text GitHub renders for a heading's Markdown, which its slug is made from."""
    text = without_code_spans(raw, keep_content=True)
    text = re.sub(r"!\[([^\]]*)\]\([^)]*\)", r"\1", text)  # images: their alt text
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", text)  # links: their text
    text = re.sub(r"<[^>]+>", "", text)  # HTML tags
    text = re.sub(r"(\*{1,3}|_{1,3})(\S(?:.*?\S)?)\1", r"\2", text)  # emphasis
    return text.strip()


def slug(text):
    """github-slugger: lower case, punctuation and symbols dropped, spaces to hyphens."""
    kept = []
    for ch in text.lower():
        category = unicodedata.category(ch)
        if ch in " -_" or category[0] in "LNM" or category == "Pc":
            kept.append(ch)
    return "".join(kept).replace(" ", "-")


def anchors(path, cache={}):
    if path not in cache:
        found, seen = set(), {}
        text = path.read_text(encoding="utf-8")
        previous = None
        for _, line in prose_lines(text):
            title = None
            match = ATX.match(line)
            if match and (match.group(2) or "").strip():
                title = match.group(2)
            elif SETEXT.match(line) and previous and previous.strip() and not ATX.match(previous) \
                    and not previous.lstrip().startswith(("|", "-", "*", ">")):
                title = previous
            if title is not None:
                base = slug(heading_text(title))
                candidate, n = base, seen.get(base, 0)
                while candidate in found:
                    n += 1
                    candidate = f"{base}-{n}"
                seen[base] = n
                found.add(candidate)
            found.update(HTML_ANCHOR.findall(line))
            previous = line
        cache[path] = found
    return cache[path]


def links(text):
    for number, line in prose_lines(text):
        bare = without_code_spans(line)
        for match in INLINE_LINK.finditer(bare):
            yield number, match.group(3).strip("<>")
        match = REFERENCE_DEF.match(bare)
        if match:
            yield number, match.group(2).strip("<>")


def check_links(path):
    problems = []
    for number, target in links(path.read_text(encoding="utf-8")):
        if not target or SCHEME.match(target):
            continue
        where = f"{rel(path)}:{number}: {target}"
        file_part, _, fragment = target.partition("#")
        file_part = unquote(file_part)
        if file_part:
            base = ROOT if file_part.startswith("/") else path.parent
            resolved = (base / file_part.lstrip("/")).resolve()
        else:
            resolved = path
        if not resolved.exists():
            problems.append(f"{where}: no such file or directory")
            continue
        if resolved != ROOT and ROOT not in resolved.parents:
            problems.append(f"{where}: outside the repository")
            continue
        if not fragment:
            continue
        fragment = unquote(fragment)
        if resolved.is_file() and resolved.suffix.lower() == ".md":
            if fragment not in anchors(resolved):
                problems.append(f"{where}: no heading #{fragment} in {rel(resolved)}")
        elif not (resolved.is_file() and LINE_ANCHOR.match(fragment)):
            problems.append(f"{where}: cannot check #{fragment} in {rel(resolved)}")
    return problems


def tracker_hits(paths):
    hits = []
    for path in paths:
        try:
            text = path.read_text(encoding="utf-8")
        except (UnicodeDecodeError, OSError):
            continue
        for number, line in enumerate(text.splitlines(), 1):
            if TRACKER_WORD.search(line):
                hits.append(f"{rel(path)}:{number}: {line.strip()}")
    return hits


def figures(path):
    found = set()
    for _, line in prose_lines(path.read_text(encoding="utf-8")):
        for number, unit in FIGURE.findall(without_code_spans(line)):
            unit = unit.replace("μ", "µ")
            space = "" if unit in SYMBOLS else " "
            found.add(f"{number.replace('−', '-')}{space}{unit}")
    return found


def main():
    failures, docs = [], markdown_files()

    readme = ROOT / "README.md"
    lines = readme.read_bytes().count(b"\n")
    print(f"README.md: {lines} lines (at most {README_MAX_LINES})")
    if lines > README_MAX_LINES:
        failures.append(f"README.md has {lines} lines, more than {README_MAX_LINES}")

    checked = 0
    for path in docs:
        problems = check_links(path)
        checked += sum(1 for _ in links(path.read_text(encoding="utf-8")))
        failures += [f"broken link: {p}" for p in problems]
    print(f"links: {checked} in {len(docs)} files ({', '.join(rel(p) for p in docs)})")

    sources = sorted(p for p in (ROOT / "src").rglob("*") if p.is_file())
    hits = tracker_hits(docs + sources)
    print(f"tracker references: {len(hits)} in the documents and {len(sources)} files under src/")
    failures += [f"tracker reference: {h}" for h in hits]

    where = {}
    for path in docs:
        for figure in figures(path):
            where.setdefault(figure, []).append(rel(path))
    repeated = {f: ps for f, ps in where.items() if len(ps) > 1}
    for figure in sorted(repeated, key=lambda f: (repeated[f], f)):
        print(f"warning: {figure} appears in {', '.join(repeated[figure])}")

    for failure in failures:
        print(f"FAIL {failure}")
    print("ok" if not failures else f"{len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
