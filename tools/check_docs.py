#!/usr/bin/env python3
"""Check that what README.md and docs/*.md name still exists (`just lint` runs it).

- repository paths (`solver/tests/fsi_tube.rs`, `cases/carotid.toml`, `docs/analysis/`):
  a token whose first component is a top-level folder of the repository. Not checked:
  placeholders (`<case>`, `CASE`, `step_NNNNNN.vtu`, `*`), what git ignores, the stages'
  outputs (`extract/indices.vtu` is a simulation's `extract/` folder, not the crate's: a
  missing file of an output kind, `.parquet`, `.vtu`, ...), and paths in a quoted error line;
- relative Markdown links (`[fsi.md](fsi.md)`), from the doc's own folder;
- tests as the docs cite them in code: `cargo test ... -p CRATE --test NAME` and
  `CRATE --test NAME [fn_name]`: the test target exists (a `[[test]]` of CRATE's Cargo.toml,
  CRATE/tests/NAME.rs or CRATE/tests/NAME/main.rs) and, where a function is named, so does
  `fn fn_name` in it (`fn_name…` is a prefix); likewise `--bench NAME` and `--example NAME`;
- `just RECIPE` in code: the recipe is in the Justfile;
- equation numbers: every equation docs/architecture.md cites (its table's first column,
  "eq. N", "eqs. N–M") and every "method.md eq. N" of any doc is one docs/method.md numbers
  (`**(N)**`), and architecture.md's table lists each of them.

Prints `doc:line: what is missing` per miss and exits 1 if there is any. Standard library only;
run from anywhere (the repository is this file's parent's parent).
"""

import re
import subprocess
import sys
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TOP = [
    "analytic", "cases", "docs", "extract", "fem", "fuzz", "geometry", "linalg", "meshing",
    "pipeline", "report", "solver", "tests", "tools", "petsc", "umfpack", "cholmod", ".ci",
]
# A path token: a top-level folder, then path characters; not preceded by what would make it
# the tail of a longer path or a URL.
PATH = re.compile(
    r"(?<![\w./\-])((?:%s)/[\w.\-/<>*?{}…]*)" % "|".join(re.escape(t) for t in TOP)
)
LINK = re.compile(r"\]\(([^()\s]+)\)")
CODE_SPAN = re.compile(r"`([^`]+)`")
IDENT = re.compile(r"^[A-Za-z_]\w*(?:…|\.\.\.)?$")
# What the stages write: named in the docs relative to an output folder, never committed.
OUTPUT = (".parquet", ".vtu", ".pvd", ".stamp", ".png", ".svg", ".html", ".msh", ".brep",
          ".geo", ".bin", ".lock")
# Cargo's target kinds: (flag, Cargo.toml table, folder).
TARGETS = (("--test", "test", "tests"), ("--bench", "bench", "benches"),
           ("--example", "example", "examples"))
CHECKED = Counter()  # what was checked, by kind, for the summary line


def line_of(text, pos):
    return text.count("\n", 0, pos) + 1


def placeholder(path):
    """A name standing for many (CASE.toml, <case>, step_NNNNNN.vtu, *.svg), not a file."""
    if re.search(r"[<>*?{}…]", path):
        return True
    for part in path.split("/"):
        stem = part.split(".")[0]
        if re.fullmatch(r"[A-Z][A-Z0-9_]*", stem) or "NNN" in stem:
            return True
    return False


def ignored(path):
    """Whether git ignores the path (target/, fuzz/artifacts/, ...): an output, not a file."""
    try:
        r = subprocess.run(
            ["git", "-C", str(ROOT), "check-ignore", "-q", "--no-index", path],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )
        return r.returncode == 0
    except OSError:
        return False


def crates():
    """Crate name -> (folder, {test name: file}) for every top-level folder with a Cargo.toml."""
    found = {}
    for d in sorted(ROOT.iterdir()):
        toml = d / "Cargo.toml"
        if not toml.is_file():
            continue
        text = toml.read_text(encoding="utf-8")
        m = re.search(r'^\[package\][^\[]*?^name\s*=\s*"([^"]+)"', text, re.M | re.S)
        name = m.group(1) if m else d.name
        declared = {}
        for _, table, folder in TARGETS:
            for block in re.findall(r"^\[\[%s\]\]\n((?:(?!^\[).*\n?)*)" % table, text, re.M):
                n = re.search(r'^name\s*=\s*"([^"]+)"', block, re.M)
                p = re.search(r'^path\s*=\s*"([^"]+)"', block, re.M)
                if n:
                    f = p.group(1) if p else f"{folder}/{n.group(1)}.rs"
                    declared[(folder, n.group(1))] = (d / f).resolve()
        found[name] = (d, declared)
        found.setdefault(d.name, (d, declared))
    return found


def target_files(crate, folder, name, known):
    """The files of CRATE's test (bench, example) NAME in `folder`, or [] if it has none."""
    root, declared = known[crate]
    if (folder, name) in declared:
        f = declared[(folder, name)]
        return [f] if f.is_file() else []
    single = root / folder / f"{name}.rs"
    if single.is_file():
        return [single]
    main = root / folder / name / "main.rs"
    if main.is_file():
        return sorted(main.parent.rglob("*.rs"))
    return []


def recipes():
    names = set()
    for line in (ROOT / "Justfile").read_text(encoding="utf-8").splitlines():
        m = re.match(r"alias\s+([\w-]+)\s*:=", line)
        if m:
            names.add(m.group(1))
            continue
        m = re.match(r"@?([A-Za-z_][\w-]*)\b[^:]*:(?!=)", line)
        if m and not line.startswith((" ", "\t", "#")):
            names.add(m.group(1))
    return names


def method_equations():
    text = (ROOT / "docs" / "method.md").read_text(encoding="utf-8")
    return set(re.findall(r"\*\*\((\d+[a-z]?)\)\*\*", text))


def expand(first, last):
    """'6', '9' -> 6..9; a lettered number stands alone."""
    if first.isdigit() and last.isdigit() and int(first) <= int(last):
        return [str(k) for k in range(int(first), int(last) + 1)]
    return [first, last]


def code_pieces(text):
    """(offset, code) for every inline code span and every line of a fenced block."""
    pieces, fenced, pos = [], False, 0
    prose = []
    for line in text.splitlines(keepends=True):
        if line.lstrip().startswith("```"):
            fenced = not fenced
        elif fenced:
            pieces.append((pos, line))
        else:
            prose.append((pos, line))
        pos += len(line)
    # Inline spans may run over a line break, not over a paragraph's end (a blank line).
    masked = list(text)
    for off, line in pieces:
        masked[off:off + len(line)] = [" " if c != "\n" else c for c in line]
    masked = "".join(masked)
    for paragraph in re.finditer(r"(?:[^\n]*\S[^\n]*(?:\n|$))+", masked):
        for m in CODE_SPAN.finditer(paragraph.group()):
            pieces.append((paragraph.start() + m.start(1), m.group(1)))
    return pieces


def check_tests(doc, text, known, report):
    flags = {flag: folder for flag, _, folder in TARGETS}
    for off, code in code_pieces(text):
        words = code.split()
        if not flags.keys() & set(words):
            continue
        crate = None
        if "-p" in words and words.index("-p") + 1 < len(words):
            crate = words[words.index("-p") + 1]
        elif words[0] != "cargo":
            crate = words[0]
        for k, w in enumerate(words):
            if w not in flags or k + 1 >= len(words):
                continue
            name = words[k + 1]
            if not re.fullmatch(r"\w+", name):
                continue
            where = f"{doc}:{line_of(text, off)}"
            CHECKED["cargo targets"] += 1
            if crate is None or crate not in known:
                report(f"{where}: no crate {crate!r} for `{w} {name}`")
                continue
            files = target_files(crate, flags[w], name, known)
            if not files:
                report(f"{where}: no {w[2:]} {name} in crate {crate}")
                continue
            fn = words[k + 2] if w == "--test" and k + 2 < len(words) else ""
            if not IDENT.match(fn):
                continue
            # `CRATE --test NAME fn_name` names a function (`fn_name…` begins one); cargo's
            # filter after the test's name matches any test whose name contains it.
            stem = fn.rstrip(".…")
            before = r"\w*" if words[0] == "cargo" else ""
            after = r"\w*" if words[0] == "cargo" or stem != fn else r"\b"
            pattern = r"\bfn\s+" + before + re.escape(stem) + after
            CHECKED["test functions"] += 1
            if not any(re.search(pattern, f.read_text(encoding="utf-8")) for f in files):
                report(f"{where}: no fn {fn} in {files[0].relative_to(ROOT)}")


def check_recipes(doc, text, have, report):
    for off, code in code_pieces(text):
        for m in re.finditer(r"(?<![\w-])just\s+([^`;&|\n]*(?:\|[\w-]+)*[^`;&\n]*)", code):
            for w in m.group(1).split():
                if "=" in w or w.startswith("-"):
                    continue  # a variable's value or a flag before the recipe
                for name in w.split("|"):
                    if re.fullmatch(r"[A-Z][A-Z0-9_]*", name) or not re.fullmatch(r"[\w-]+", name):
                        continue  # a placeholder (`just STAGE CASE`)
                    CHECKED["recipes"] += 1
                    if name not in have:
                        report(f"{doc}:{line_of(text, off + m.start())}: no recipe `just {name}` in the Justfile")
                break


def check_paths(doc, path, text, report):
    quoted = [m.span() for m in CODE_SPAN.finditer(text) if m.group(1).startswith("error:")]
    for m in PATH.finditer(text):
        token = m.group(1).rstrip(".,:;)")
        if placeholder(token):
            continue
        CHECKED["paths"] += 1
        if (ROOT / token).exists():
            continue
        if token.endswith(OUTPUT) or any(a <= m.start() < b for a, b in quoted):
            continue
        if not ignored(token):
            report(f"{doc}:{line_of(text, m.start())}: no file {token}")
    for m in LINK.finditer(text):
        target = m.group(1).split("#")[0]
        if not target or re.match(r"[a-z]+:", target):
            continue
        CHECKED["links"] += 1
        if not (path.parent / target).exists():
            report(f"{doc}:{line_of(text, m.start())}: broken link {m.group(1)}")


def check_equations(doc, text, numbered, report):
    if doc == "docs/architecture.md":
        section = text.find("## Where each equation")
        listed = set()
        for m in re.finditer(r"^\|([^|\n]*)\|", text[section:], re.M):
            cell, off = m.group(1), section + m.start()
            for first, last in re.findall(r"\((\d+[a-z]?)\)\s*[–-]\s*\((\d+[a-z]?)\)", cell):
                for n in expand(first, last):
                    listed.add(n)
            for n in re.findall(r"\((\d+[a-z]?)\)", cell):
                listed.add(n)
                CHECKED["equation numbers"] += 1
                if n not in numbered:
                    report(f"{doc}:{line_of(text, off)}: ({n}) is not an equation of docs/method.md")
        for n in sorted(numbered - listed, key=lambda s: (int(re.match(r"\d+", s).group()), s)):
            report(f"{doc}: method.md's ({n}) is not in the equation table")
        refs = re.finditer(r"\beqs?\.\s*\(?(\d+[a-z]?)\)?(?:\s*[–-]\s*\(?(\d+[a-z]?)\)?)?", text)
    else:
        refs = re.finditer(
            r"method\.md(?:'s)?\s+eqs?\.\s*\(?(\d+[a-z]?)\)?(?:\s*[–-]\s*\(?(\d+[a-z]?)\)?)?", text
        )
    for m in refs:
        for n in expand(m.group(1), m.group(2)) if m.group(2) else [m.group(1)]:
            CHECKED["equation numbers"] += 1
            if n not in numbered:
                report(f"{doc}:{line_of(text, m.start())}: eq. {n} is not an equation of docs/method.md")


def main():
    misses = []
    known, have, numbered = crates(), recipes(), method_equations()
    for path in [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md")):
        doc = path.relative_to(ROOT).as_posix()
        text = path.read_text(encoding="utf-8")
        check_paths(doc, path, text, misses.append)
        check_tests(doc, text, known, misses.append)
        check_recipes(doc, text, have, misses.append)
        check_equations(doc, text, numbered, misses.append)
    for line in misses:
        print(line)
    checked = ", ".join(f"{n} {kind}" for kind, n in sorted(CHECKED.items()))
    if misses:
        print(f"check_docs: {len(misses)} missing ({checked} checked)", file=sys.stderr)
    else:
        print(f"check_docs: README.md and docs/*.md: {checked} checked, none missing")
    return 1 if misses else 0


if __name__ == "__main__":
    sys.exit(main())
