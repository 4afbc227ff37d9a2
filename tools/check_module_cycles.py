#!/usr/bin/env python3
"""Check that no module of a workspace crate imports one that imports it back (`just lint`).

For each crate named (default: every member of the workspace with a library), it reads
cargo-modules' dependency graph of the library (`cargo modules dependencies --package CRATE
--lib --layout dot`: its items, what owns each, and the items each one uses in its `use`
declarations and signatures), puts every item in the module that owns it, and looks for a
cycle among the modules along the "uses" edges (a module owning a submodule is no use of it).

Why not `cargo modules dependencies --acyclic`: that checks the items' graph, in which a type
owns its methods and a method taking `&self` uses its type, so every crate with a method has a
"cycle" (cargo-modules 0.27). For the same reason the methods' own edges are left out here:
the graph gives a method to its type's module even when its `impl` is in another module
(`impl TaggedMesh` in `vtu.rs`), and the module that holds the `impl` imports what its
signatures name anyway. The blind spots: paths written in full inside function bodies or
method signatures (`crate::a::f()` without a `use`) are not seen.

Prints each cycle's modules and the items behind each edge between them, and exits 1 if
there is any. `--known-cycle CRATE` reports CRATE's cycles without failing, and fails once it
has none, so that the exception is removed with the cycle. Needs cargo-modules 0.27
(`bash tools/setup.sh --lint`). Standard library only; run from anywhere in the repository.

    python3 tools/check_module_cycles.py [--known-cycle CRATE ...] [CRATE ...]
"""

import json
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
NODE = re.compile(r'^\s*"([^"]+)" \[label="[^"]*"[^\]]*\]; // "([^"]+)" node$')
EDGE = re.compile(r'^\s*"([^"]+)" -> "([^"]+)" \[label="(owns|uses)"')


def library_crates():
    """The workspace members with a library target, by their crate name."""
    meta = json.loads(subprocess.run(
        ["cargo", "metadata", "--no-deps", "--format-version", "1"],
        cwd=ROOT, check=True, capture_output=True, text=True).stdout)
    members = set(meta["workspace_members"])
    out = []
    for p in meta["packages"]:
        if p["id"] in members and any("lib" in t["kind"] for t in p["targets"]):
            out.append(p["name"])
    return sorted(out)


def graph(package):
    """(kind by node, owner by node, uses edges) of the package's library."""
    run = subprocess.run(
        ["cargo", "modules", "dependencies", "--package", package, "--lib", "--layout", "dot"],
        cwd=ROOT, capture_output=True, text=True)
    if run.returncode != 0:
        sys.exit(f"{package}: cargo modules dependencies failed:\n{run.stderr.strip()}")
    kinds, owner, uses = {}, {}, []
    for line in run.stdout.splitlines():
        if m := NODE.match(line):
            kinds[m[1]] = m[2]
        elif m := EDGE.match(line):
            if m[3] == "owns":
                owner[m[2]] = m[1]
            else:
                uses.append((m[1], m[2]))
    return kinds, owner, uses


def module_of(node, kinds, owner):
    """The module (or the crate) that owns `node`, through its owners."""
    while kinds.get(node) not in ("mod", "crate"):
        if node not in owner:
            return None
        node = owner[node]
    return node


def cycles(package):
    """Each strongly connected set of the package's modules (more than one), with the edges
    inside it and the items behind each."""
    kinds, owner, uses = graph(package)
    crate = package.replace("-", "_")
    ours = {n for n in kinds if n == crate or n.startswith(crate + "::")}
    edges = {}
    for a, b in uses:
        if a not in ours or b not in ours:
            continue
        # A method (or any item of an impl or a trait): its impl may be in another module.
        if kinds.get(a) not in ("mod", "crate") and kinds.get(owner.get(a)) not in ("mod", "crate"):
            continue
        ma, mb = module_of(a, kinds, owner), module_of(b, kinds, owner)
        if ma and mb and ma != mb:
            edges.setdefault((ma, mb), []).append((a, b))
    succ = {}
    for a, b in edges:
        succ.setdefault(a, set()).add(b)
    # Tarjan's strongly connected components.
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(succ.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in sorted(succ):
        if v not in index:
            visit(v)
    return [(comp, {e: edges[e] for e in edges if e[0] in comp and e[1] in comp})
            for comp in out]


def main():
    args, known = sys.argv[1:], set()
    while "--known-cycle" in args:
        i = args.index("--known-cycle")
        known.add(args[i + 1])
        del args[i:i + 2]
    tool = subprocess.run(["cargo", "modules", "--version"], capture_output=True, text=True)
    if tool.returncode != 0:
        sys.exit("check_module_cycles: cargo-modules is not installed "
                 "(bash tools/setup.sh --lint, or cargo install cargo-modules --version 0.27.0 --locked)")
    crates = args or library_crates()
    failed = False
    for c in crates:
        found = cycles(c)
        if not found:
            if c in known:
                print(f"{c}: no module import cycle: remove --known-cycle {c}")
                failed = True
            else:
                print(f"{c}: no module import cycle")
            continue
        failed = failed or c not in known
        for comp, edges in found:
            what = "known, not failing" if c in known else "modules importing each other"
            print(f"{c}: {what}: {', '.join(comp)}")
            for (a, b), items in sorted(edges.items()):
                shown = ", ".join(f"{x} -> {y}" for x, y in sorted(items)[:3])
                more = f" (+{len(items) - 3})" if len(items) > 3 else ""
                print(f"    {a} -> {b}: {shown}{more}")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
