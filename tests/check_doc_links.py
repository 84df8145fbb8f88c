#!/usr/bin/python3
"""Every relative link and image in the repository's Markdown files resolves.

    tests/check_doc_links.py SOURCE_DIR [FILE.md ...]

Checks README.md, ARCHITECTURE.md and every *.md under docs/ and data/ (or
the files given): for each link or image that is not a URL (inline
[text](target), ![alt](target), reference definitions [ref]: target,
<a href>, <img src>), the target file or folder exists relative to the file
that links to it; for a target with an #anchor in a Markdown file (or a bare
#anchor: the file itself) a heading of that file has that anchor under
GitHub's rules (lower case; every character that is not a letter, digit,
'_', '-' or space dropped; each space a '-'; a repeated anchor gets -1, -2,
...). Links inside code spans and fenced code blocks are not links.
Prints one line per broken link (file:line: target: why) and exits 1 if
there is any.
"""
import re
import sys
import urllib.parse
from pathlib import Path

PROG = "check_doc_links"

FENCE = re.compile(r"^ {0,3}(`{3,}|~{3,})")
ATX = re.compile(r"^ {0,3}(#{1,6})[ \t]+(.*?)[ \t]*#*[ \t]*$")
SETEXT = re.compile(r"^ {0,3}(=+|-+)[ \t]*$")
CODE_SPAN = re.compile(r"(`+)(.+?)\1")
# [text](target "title") and ![alt](target); the target may be <...>.
INLINE = re.compile(r"!?\[(?:[^\[\]]|\[[^\[\]]*\])*\]\(\s*(<[^>]*>|[^\s()]*(?:\([^\s()]*\)[^\s()]*)*)(?:\s+[\"'(][^)]*)?\s*\)")
REFDEF = re.compile(r"^ {0,3}\[[^\]]+\]:\s*(<[^>]*>|\S+)")
HTML_ATTR = re.compile(r"<(?:a|img)\b[^>]*?\b(?:href|src)\s*=\s*[\"']([^\"']*)[\"']", re.IGNORECASE)
HTML_ID = re.compile(r"<[a-z]+\b[^>]*?\b(?:id|name)\s*=\s*[\"']([^\"']*)[\"']", re.IGNORECASE)
URL = re.compile(r"^[a-z][a-z0-9+.-]*:", re.IGNORECASE)  # http:, https:, mailto:, ...


def slug(text):
    """GitHub's anchor of a heading's text."""
    text = re.sub(r"!\[([^\]]*)\]\([^)]*\)", r"\1", text)  # images: their alt text
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", text)  # links: their text
    text = re.sub(r"<[^>]+>", "", text)  # inline HTML
    return re.sub(r"[^\w\- ]", "", text.strip().lower()).replace(" ", "-")


def lines_outside_code(text):
    """(line number, line) for the lines outside fenced code blocks, code spans blanked."""
    fence = None
    for n, line in enumerate(text.splitlines(), 1):
        m = FENCE.match(line)
        if fence is None and m:
            fence = m.group(1)[0] * len(m.group(1))
            continue
        if fence is not None:
            if line.strip().startswith(fence) and set(line.strip()) <= {fence[0]}:
                fence = None
            continue
        yield n, CODE_SPAN.sub(lambda s: " " * len(s.group(0)), line)


def anchors_of(path, cache):
    if path not in cache:
        seen = {}
        anchors = set()
        prev = None
        for _, line in lines_outside_code(path.read_text(encoding="utf-8")):
            heading = None
            m = ATX.match(line)
            if m:
                heading = m.group(2)
            elif prev is not None and prev.strip() and SETEXT.match(line) and not ATX.match(prev):
                heading = prev
            if heading is not None:
                base = slug(heading)
                k = seen.get(base, 0)
                anchors.add(base if k == 0 else f"{base}-{k}")
                seen[base] = k + 1
            anchors.update(a for a in HTML_ID.findall(line))
            prev = line
        cache[path] = anchors
    return cache[path]


def targets(text):
    for n, line in lines_outside_code(text):
        for m in INLINE.finditer(line):
            yield n, m.group(1)
        m = REFDEF.match(line)
        if m:
            yield n, m.group(1)
        for t in HTML_ATTR.findall(line):
            yield n, t


def check(md, root, cache):
    errors = []
    for n, target in targets(md.read_text(encoding="utf-8")):
        target = target.strip("<>").strip()
        if not target or URL.match(target):
            continue
        path_part, _, anchor = target.partition("#")
        path_part = urllib.parse.unquote(path_part.split("?", 1)[0])
        if path_part.startswith("/"):
            dest = root / path_part.lstrip("/")
        elif path_part:
            dest = md.parent / path_part
        else:
            dest = md
        where = f"{md.relative_to(root)}:{n}: {target}"
        if not dest.exists():
            errors.append(f"{where}: no such file or folder")
            continue
        if anchor and dest.is_file() and dest.suffix.lower() == ".md":
            if urllib.parse.unquote(anchor).lower() not in anchors_of(dest.resolve(), cache):
                errors.append(f"{where}: no heading with anchor #{anchor} in {dest.resolve().relative_to(root)}")
    return errors


def main():
    if len(sys.argv) < 2:
        sys.exit(f"usage: {PROG} SOURCE_DIR [FILE.md ...]")
    root = Path(sys.argv[1]).resolve()
    if sys.argv[2:]:
        files = [Path(f).resolve() for f in sys.argv[2:]]
    else:
        files = [root / "README.md", root / "ARCHITECTURE.md"]
        for folder in ("docs", "data"):
            files += sorted((root / folder).rglob("*.md"))
    files = [f for f in files if f.exists()]
    if not files:
        sys.exit(f"{PROG}: error: no Markdown files under {root}")
    cache = {}
    errors = []
    links = 0
    for md in files:
        found = check(md, root, cache)
        errors += found
        links += sum(1 for _ in targets(md.read_text(encoding="utf-8")))
    for e in errors:
        print(e)
    print(f"{PROG}: {len(files)} files, {links} links and images, {len(errors)} broken")
    sys.exit(1 if errors else 0)


if __name__ == "__main__":
    main()
