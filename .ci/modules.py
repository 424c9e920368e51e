#!/usr/bin/env python3
"""The module graph of src/: which module uses which, and its import circles.

A module is a file (foo.rs or foo/mod.rs is `foo`); an edge a -> b is any path
`crate::b::...` or `super::...` in a's code that names b's items (nested
modules count as their parents' children: api::routes::passes is under
api::routes). Circles are listed between modules of the same parent, the
level at which the layering rules of ARCHITECTURE.md are stated, and between
top-level modules. Exits 1 when there is a circle.

    python3 .ci/modules.py            # circles only
    python3 .ci/modules.py --graph    # every edge, then the circles
"""
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent / "src"
ARCHITECTURE = ROOT.parent / "ARCHITECTURE.md"


def layers():
    """{module path: layer} from ARCHITECTURE.md's text blocks."""
    found = {}
    block = None
    for line in ARCHITECTURE.read_text().splitlines():
        if line.strip() in ("layers", "api layers"):
            block = () if line.strip() == "layers" else ("api",)
            continue
        if line.startswith("```"):
            block = None
            continue
        m = re.match(r"\s+(\d+)\s+([\w, ]+?)(?:\s{2,}|$)", line) if block is not None else None
        if m:
            for name in m.group(2).split(","):
                found[block + (name.strip(),)] = int(m.group(1))
    return found


def module_of(path):
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "mod":
        parts.pop()
    if parts in (["lib"], ["main"]):
        return ()
    return tuple(parts)


def strip(text):
    # Comments and string literals name no module.
    text = re.sub(r"//[^\n]*", "", text)
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    text = re.sub(r'r#*"(?:.|\n)*?"#*', '""', text)
    return re.sub(r'"(?:\\.|[^"\\])*"', '""', text)


def expand_uses(text):
    """Every `use a::{b, c::{d}}` as the paths a::b, a::c::d."""
    paths = []
    for m in re.finditer(r"\buse\s+([^;]+);", text):
        stack = [m.group(1).replace(" ", "").replace("\n", "")]
        while stack:
            item = stack.pop()
            brace = item.find("{")
            if brace < 0:
                paths.append(item)
                continue
            prefix, inner = item[:brace], item[brace + 1 : item.rindex("}")]
            depth, start = 0, 0
            for i, ch in enumerate(inner + ","):
                if ch in "{":
                    depth += 1
                elif ch == "}":
                    depth -= 1
                elif ch == "," and depth == 0:
                    if inner[start:i]:
                        stack.append(prefix + inner[start:i])
                    start = i + 1
    return paths


def main():
    modules = {module_of(p): p for p in ROOT.rglob("*.rs")}
    known = set(modules)
    edges = set()
    for module, path in modules.items():
        text = strip(path.read_text())
        # The test modules of a file may use what they like.
        text = re.split(r"#\[cfg\(test\)\]\s*mod\s+tests", text)[0]
        paths = expand_uses(text) + re.findall(r"\b(?:crate|super)(?:::\w+)+", text)
        for p in paths:
            parts = p.split("::")
            if parts[0] == "crate":
                target = parts[1:]
            elif parts[0] == "super":
                base = list(module)
                while parts and parts[0] == "super":
                    base.pop()
                    parts = parts[1:]
                target = base + parts
            elif parts[0] == "self":
                target = list(module) + parts[1:]
            else:
                continue
            # The longest known module the path names.
            for n in range(len(target), 0, -1):
                if tuple(target[:n]) in known:
                    t = tuple(target[:n])
                    if t != module and module[: len(t)] != t:
                        edges.add((module, t))
                    break
    # Edges between siblings (at every level) and between top-level modules.
    def sibling_edge(a, b):
        n = 0
        while n < min(len(a), len(b)) and a[n] == b[n]:
            n += 1
        if n >= len(a) or n >= len(b):
            return None
        return (a[: n + 1], b[: n + 1])

    graph = {}
    for a, b in edges:
        e = sibling_edge(a, b)
        if e:
            graph.setdefault(e[0], set()).add(e[1])
    if "--graph" in sys.argv:
        for a in sorted(graph):
            print("::".join(a), "->", ", ".join(sorted("::".join(b) for b in graph[a])))
    # Tarjan's strongly connected components.
    index, low, on, stack, sccs, counter = {}, {}, set(), [], [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            scc = []
            while True:
                w = stack.pop()
                on.discard(w)
                scc.append(w)
                if w == v:
                    break
            if len(scc) > 1:
                sccs.append(scc)

    sys.setrecursionlimit(10000)
    for v in sorted(set(graph) | {b for bs in graph.values() for b in bs}):
        if v not in index:
            visit(v)
    for scc in sccs:
        names = sorted("::".join(v) for v in scc)
        print("circle:", " <-> ".join(names))
        for a in scc:
            for b in graph.get(a, ()):
                if b in scc:
                    print("   ", "::".join(a), "->", "::".join(b))
    level = layers()
    upward = 0
    for a in sorted(graph):
        for b in sorted(graph[a]):
            if a in level and b in level and level[a] <= level[b]:
                print("up:", "::".join(a), f"(layer {level[a]}) ->", "::".join(b), f"(layer {level[b]})")
                upward += 1
    missing = [m for m in sorted(modules) if len(m) == 1 and m not in level] + [
        m for m in sorted(modules) if len(m) == 2 and m[0] == "api" and m not in level and m != ("api",)
    ]
    for m in missing:
        print("not in ARCHITECTURE.md's layers:", "::".join(m))
    print(f"{len(modules)} modules, {len(edges)} uses, {len(sccs)} circles, {upward} upward uses")
    return 1 if sccs or upward or missing else 0


if __name__ == "__main__":
    sys.exit(main())
