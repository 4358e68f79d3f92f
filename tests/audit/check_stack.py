#!/usr/bin/env python3
"""Verifies: REQ-KER-045, REQ-KER-043 (no recursion; loop bounds are by inspection)
Read the .su files gcc's -fstack-usage wrote beside the kernel
audit objects, and the .ci call graphs of -fcallgraph-info=su; report the
largest frame and the deepest (by bytes) call path; fail if a frame is dynamic
or larger than --max-frame, or if the call graph has a cycle (recursion).
Usage: check_stack.py --max-frame N [--report FILE] OBJ..."""
import argparse
import os
import re
import sys


def su_file(obj):
    base = obj[:-2] if obj.endswith(".o") else obj
    for cand in (base + ".su", obj + ".su"):
        if os.path.exists(cand):
            return cand
    return None


def ci_file(obj):
    base = obj[:-2] if obj.endswith(".o") else obj
    for cand in (base + ".ci", obj + ".ci"):
        if os.path.exists(cand):
            return cand
    return None


def read_frames(obj, max_frame, frames, problems):
    """The frame sizes of one object's .su file into `frames`; unbounded or too large ones are problems."""
    su = su_file(obj)
    if su is None:
        problems.append(f"{obj}: no .su file (build with -fstack-usage)")
        return
    for line in open(su):
        parts = line.rstrip("\n").split("\t")
        if len(parts) != 3:
            continue
        where, size, kind = parts
        func = where.split(":")[-1]
        frames[func] = int(size)
        if "dynamic" in kind and "bounded" not in kind:
            problems.append(f"{where}: unbounded dynamic stack frame ({kind})")
        if int(size) > max_frame:
            problems.append(f"{where}: frame {size} bytes > {max_frame}")


def read_call_graph(obj, node_size, node_name, edges):
    """Nodes (frame size, name) and edges of one object's -fcallgraph-info file, when it has one."""
    ci = ci_file(obj)
    if not ci:
        return
    text = open(ci).read()
    for m in re.finditer(r'node:\s*\{\s*title:\s*"([^"]+)"\s*label:\s*"([^"]*)"', text):
        sz = re.search(r'(\d+) bytes \(', m.group(2))
        if sz:
            node_size[m.group(1)] = int(sz.group(1))
            node_name[m.group(1)] = m.group(2).split("\\n")[0]
    for m in re.finditer(r'edge:\s*\{\s*sourcename:\s*"([^"]+)"\s*targetname:\s*"([^"]+)"', text):
        edges.setdefault(m.group(1), set()).add(m.group(2))


def deepest_path(edges, node_size, node_name, problems):
    """The deepest stack over the call graph from the C API's entry points: (bytes, [function names]);
    recursion is a problem."""
    memo = {}

    def deepest(node, stack):
        if node in stack:
            problems.append("recursion: " + " -> ".join(list(stack) + [node]))
            return 0, [node]
        if node in memo:
            return memo[node]
        stack.append(node)
        best = (0, [])
        for nxt in edges.get(node, ()):
            d, path = deepest(nxt, stack)
            if d > best[0]:
                best = (d, path)
        stack.pop()
        memo[node] = (node_size.get(node, 0) + best[0], [node] + best[1])
        return memo[node]

    roots = [n for n in edges if n.startswith("ssm_")] or list(edges)
    worst = (0, [])
    for r in roots + [n for n in node_size if n.startswith("ssm_")]:
        d = deepest(r, [])
        if d[0] > worst[0]:
            worst = d
    return worst[0], [node_name.get(n, n).split("(")[0] for n in worst[1]]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--max-frame", type=int, required=True)
    ap.add_argument("--report")
    ap.add_argument("objs", nargs="+")
    a = ap.parse_args()
    frames, edges, node_size, node_name, problems = {}, {}, {}, {}, []
    for obj in a.objs:
        read_frames(obj, a.max_frame, frames, problems)
        read_call_graph(obj, node_size, node_name, edges)
    if not frames:
        problems.append("no stack usage data")
    worst = deepest_path(edges, node_size, node_name, problems)
    big = max(frames.items(), key=lambda kv: kv[1]) if frames else ("-", 0)
    lines = [f"largest frame: {big[0]} {big[1]} bytes",
             f"deepest path: {worst[0]} bytes: {' -> '.join(worst[1]) if worst[1] else '(no call graph)'}",
             f"functions: {len(frames)}, limit per frame: {a.max_frame} bytes"]
    lines += ["problem: " + p for p in problems]
    report = "\n".join(lines) + "\n"
    print(report, end="")
    if a.report:
        with open(a.report, "w") as f:
            f.write(report)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
