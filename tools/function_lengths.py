#!/usr/bin/python3
"""Lengths of the C++ function bodies under src/, mpi/, io/ and app/; fails
on any body longer than --max lines that is not in the allowlist below.

    /usr/bin/python3 tools/function_lengths.py [--root DIR] [--max 120] [--top N]

A function's length is the number of lines from its opening brace to its
closing brace, both included (the signature is not counted). Registered in
ctest as `function_lengths` (LABELS unit). Exit status: 0 all within the
limit (or allowed), 1 a function over it, 2 a bad argument or folder.

How it finds functions: a simple scan, not a C++ parser. Comments, string
and character literals (raw strings included) and preprocessor lines are
blanked first; then every `{` at namespace or class scope whose text since
the previous `;`, `{` or `}` is a declarator -- it has a `)` (the parameter
list; a trailing const, noexcept, override, `-> T`, a requires-clause or a
constructor's initialiser list may follow) and no `=` before the brace -- is
a function body, and its matching `}` ends it. `namespace`, `extern "C"`,
`class`, `struct`, `union` and `enum` bodies are scopes that are searched
further; anything else (a brace initialiser, an aggregate) is skipped
whole. Lambdas and local classes count towards the function that holds
them. Limits: a constructor whose initialiser list uses braces (`x_{1}`) is
seen from its last initialiser on, so its name reads wrong (its length is
still right); braces that a macro opens or closes, or that differ between
#if branches, would throw the matching off (the code here has none: the
scan fails with exit 2 on unbalanced braces rather than guess).
"""
import argparse
import re
import sys
from pathlib import Path

# The only functions allowed over the limit, each with the reason. Keep this
# list short: shorten a function rather than add it here.
# Functions allowed over the limit, each with its reason (none at present:
# a stale entry is an error too, so the list cannot outlive its reason).
ALLOWED = set()
FOLDERS = ("src", "mpi", "io", "app")
SUFFIXES = (".hpp", ".cpp", ".h", ".cc")


def blank(text):
    """The text with comments, literals and preprocessor lines replaced by
    spaces (newlines kept, so line numbers stay)."""
    out = []
    i, n = 0, len(text)
    line_start = True
    while i < n:
        c = text[i]
        if line_start and c in " \t":
            out.append(c)
            i += 1
            continue
        if line_start and c == "#":
            # A preprocessor line, with its backslash continuations.
            while i < n and text[i] != "\n":
                if text[i] == "\\" and i + 1 < n and text[i + 1] == "\n":
                    out.append(" \n")
                    i += 2
                    continue
                out.append(" ")
                i += 1
            continue
        line_start = False
        if c == "\n":
            line_start = True
            out.append(c)
            i += 1
        elif text.startswith("//", i):
            while i < n and text[i] != "\n":
                out.append(" ")
                i += 1
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "R" and i + 1 < n and text[i + 1] == '"' and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            m = re.match(r'R"([^()\\ ]{0,16})\(', text[i:])
            if not m:
                out.append(c)
                i += 1
                continue
            end = ")" + m.group(1) + '"'
            j = text.find(end, i + m.end())
            j = n if j < 0 else j + len(end)
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == '"' or (c == "'" and not (i > 0 and text[i - 1].isalnum() and i + 1 < n and text[i + 1].isalnum())):
            # A string or character literal (a ' between digits is a digit separator).
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append(" " * (j - i))
            i = j
        else:
            out.append(c)
            i += 1
    return "".join(out)


def strip_template_args(name):
    """Runner<D>::step -> Runner::step (nested <> removed)."""
    out, depth = [], 0
    for c in name:
        if c == "<":
            depth += 1
        elif c == ">":
            depth = max(0, depth - 1)
        elif depth == 0:
            out.append(c)
    return "".join(out)


def drop_template_heads(header):
    """The header without its leading `template <...>` clauses."""
    h = header.strip()
    while h.startswith("template"):
        k = h.find("<")
        if k < 0:
            break
        depth = 0
        for j in range(k, len(h)):
            if h[j] == "<":
                depth += 1
            elif h[j] == ">":
                depth -= 1
                if depth == 0:
                    h = h[j + 1 :].strip()
                    break
        else:
            break
    return h


def classify(header):
    """('scope', name), ('function', name) or ('other', '') for the text before a `{`."""
    h = " ".join(drop_template_heads(header).split())
    if re.match(r"^(inline\s+)?namespace\b", h):
        return "scope", ""
    if re.match(r'^extern\s*$', h) or h == "extern":
        return "scope", ""
    m = re.match(r"^(?:typedef\s+)?(?:\[\[[^\]]*\]\]\s*)?(class|struct|union|enum(?:\s+class|\s+struct)?)\b\s*(?:\[\[[^\]]*\]\]\s*)?([\w:<>, ]*)", h)
    if m and "(" not in h.split(":")[0].split("{")[0]:
        name = strip_template_args(m.group(2)).split(":")[0].strip().split()
        return "scope", (name[0] if name else "")
    # An `=` outside parentheses (not a default argument, not `operator=`,
    # `==`, `<=` ...) makes it an initialiser.
    outside, depth = [], 0
    for c in re.sub(r"(operator\s*[^\s(]*|[<>!=]=|\[[^\]]*\])", "", h):
        depth += c == "("
        depth -= c == ")"
        if depth == 0:
            outside.append(c)
    if "=" in "".join(outside):
        return "other", ""
    if ")" not in h:
        return "other", ""
    # The function's name: the identifier before the first top-level `(`.
    depth = 0
    for k, c in enumerate(h):
        if c == "<":
            depth += 1
        elif c == ">":
            depth = max(0, depth - 1)
        elif c == "(" and depth == 0:
            head = h[:k].rstrip()
            op = re.search(r"(operator\s*(\(\)|[^\s(]+))$", head)
            if op:
                return "function", strip_template_args(head[: op.start()].split()[-1] if head[: op.start()].split() else "") + op.group(1).replace(" ", "")
            words = re.findall(r"[~\w:]+", strip_template_args(head))
            return "function", words[-1] if words else "?"
    return "other", ""


def functions(path, rel):
    """[(name, first line, lines)] of the function bodies in one file."""
    text = blank(path.read_text(encoding="utf-8", errors="replace"))
    found = []
    stack = []  # ('scope', name) | ('function', name, line) | ('other',)
    header_start = 0
    line = 1
    i = 0
    for i, c in enumerate(text):
        if c == "\n":
            line += 1
        elif c == "{":
            kind = stack[-1][0] if stack else "scope"
            if kind != "scope":
                stack.append(("inner",))
            else:
                what, name = classify(text[header_start:i])
                if what == "function":
                    scopes = [s[1] for s in stack if s[0] == "scope" and s[1]]
                    qualified = name if "::" in name else "::".join(scopes + [name])
                    stack.append(("function", qualified, line))
                elif what == "scope":
                    stack.append(("scope", name))
                else:
                    stack.append(("other",))
            header_start = i + 1
        elif c == "}":
            if not stack:
                raise ValueError(f"{rel}:{line}: unbalanced '}}'")
            top = stack.pop()
            if top[0] == "function":
                found.append((top[1], top[2], line - top[2] + 1))
            header_start = i + 1
        elif c == ";":
            if not stack or stack[-1][0] == "scope":
                header_start = i + 1
    if stack:
        raise ValueError(f"{rel}: unbalanced '{{' (opened by {stack[-1]})")
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--root", default=str(Path(__file__).resolve().parent.parent), help="repository root")
    ap.add_argument("--max", type=int, default=120, help="longest body allowed, in lines (default 120)")
    ap.add_argument("--top", type=int, default=0, help="also print the N longest functions")
    args = ap.parse_args()
    root = Path(args.root)
    rows = []
    for folder in FOLDERS:
        base = root / folder
        if not base.is_dir():
            print(f"function_lengths: error: no folder {base}", file=sys.stderr)
            return 2
        for p in sorted(base.rglob("*")):
            if p.suffix not in SUFFIXES or not p.is_file():
                continue
            rel = p.relative_to(root).as_posix()
            try:
                rows += [(n, rel, first, length) for name, first, length in functions(p, rel) for n in [name]]
            except ValueError as e:
                print(f"function_lengths: error: {e}", file=sys.stderr)
                return 2
    rows.sort(key=lambda r: -r[3])
    for name, rel, first, length in rows[: args.top]:
        print(f"{length:5d}  {rel}:{first}  {name}")
    over = [r for r in rows if r[3] > args.max]
    bad = [r for r in over if (r[1], r[0]) not in ALLOWED]
    for name, rel, first, length in over:
        tag = "allowed" if (rel, name) in ALLOWED else "TOO LONG"
        print(f"function_lengths: {tag}: {rel}:{first} {name}: {length} lines (limit {args.max})")
    stale = ALLOWED - {(r[1], r[0]) for r in over}
    for rel, name in sorted(stale):
        print(f"function_lengths: note: {rel} {name} is allowed but not over the limit; remove it from ALLOWED")
    print(f"function_lengths: {len(rows)} functions, {len(over)} over {args.max} lines, {len(bad)} not allowed")
    return 1 if bad or stale else 0


if __name__ == "__main__":
    sys.exit(main())
