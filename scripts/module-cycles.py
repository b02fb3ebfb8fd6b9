#!/usr/bin/env python3
"""Fails when modules of a crate import each other in a circle.

For every library module file it collects the `crate::` and `super::` paths it names
(comments and `#[cfg(test)]` code left out) and maps each to the module it lands in.
Two modules under the same parent that reach into each other's subtrees, directly or
through others, form a cycle: a module is judged with everything below it, so
`world` -> `events` -> `world::object` counts. Binaries (`src/bin`, `main.rs`) are
shells on top of their library and are not checked.

    scripts/module-cycles.py [crate folders...]   # default: every workspace member
"""

import os
import re
import sys
import tomllib

PATH = re.compile(r"\b(crate|super)((?:::\w+)+)")


def module_files(src):
    mods = {}
    for folder, dirs, files in os.walk(src):
        dirs[:] = [d for d in dirs if not (folder == src and d == "bin")]
        for name in files:
            if not name.endswith(".rs") or (folder == src and name == "main.rs"):
                continue
            path = os.path.join(folder, name)
            parts = os.path.relpath(path, src)[:-3].split(os.sep)
            if parts[-1] in ("mod", "lib"):
                parts = parts[:-1]
            mods[tuple(parts)] = path
    return mods


def code_of(path):
    text = open(path, encoding="utf-8").read().split("#[cfg(test)]")[0]
    return "\n".join(l for l in text.splitlines() if not l.strip().startswith("//"))


def sibling_edges(mods):
    edges = {}
    for module, path in mods.items():
        for match in PATH.finditer(code_of(path)):
            kind, rest = match.group(1), match.group(2).strip(":").split("::")
            base = [] if kind == "crate" else list(module[:-1])
            full = base + rest
            for k in range(len(full), 0, -1):
                target = tuple(full[:k])
                if target not in mods:
                    continue
                common = 0
                while common < min(len(module), len(target)) and module[common] == target[common]:
                    common += 1
                if common < len(module) and common < len(target):
                    a, b = module[: common + 1], target[: common + 1]
                    edges.setdefault(a, set()).add(b)
                    edges.setdefault(b, set())
                break
    return edges


def cycles(edges):
    index, low, stack, on_stack, found = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in edges[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted("::".join(m) for m in component))

    sys.setrecursionlimit(10000)
    for v in list(edges):
        if v not in index:
            visit(v)
    return found


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    crates = sys.argv[1:]
    if not crates:
        with open(os.path.join(root, "Cargo.toml"), "rb") as f:
            crates = tomllib.load(f)["workspace"]["members"]
    bad = 0
    for crate in crates:
        for component in cycles(sibling_edges(module_files(os.path.join(root, crate, "src")))):
            print(f"{crate}: modules import each other: {' <-> '.join(component)}")
            bad += 1
    print(f"module cycles: {bad} in {len(crates)} crates")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
