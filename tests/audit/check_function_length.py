#!/usr/bin/env python3
"""Verifies: REQ-ARC-002
No function of the kernel, the adapters, the command or the Python tools is
longer than LIMIT lines (from its first line to its closing brace; lambdas
count with the function that holds them), except the ones listed in
tests/audit/function_length_allow.json with a reason, and those may not grow:
each entry names its current length, and an entry whose function is gone or no
longer over the limit is refused too (the list only shrinks). C++ functions are
found with universal-ctags, Python ones with the ast module. Before the check,
planted functions of LIMIT + 1 lines (C++ and Python) must be refused and ones
of LIMIT lines accepted (the check can fail).
Usage: check_function_length.py SOURCE_DIR"""
import ast
import glob
import json
import os
import subprocess
import sys
import tempfile

LIMIT = 60
CPP = ["kernel/src/*.cpp", "adapters/*/src/*.cpp", "adapters/*/include/ssm/*/*.hpp", "apps/ssm/*.cpp",
       "adapters/robots/naoqi_bridge/*.cpp"]
PY = ["tools/*.py", "tools/*/*.py", "proofs/*.py", "tests/audit/*.py", "adapters/python/ssm_kernel/*.py",
      "adapters/robots/naoqi_bridge/*.py", "examples/*/*.py"]
CTAGS = "ctags-universal"


def cpp_functions(paths):
    """[(path, qualified name, first line, lines)] of every C++ function definition (not lambdas)."""
    if not paths:
        return []
    out = subprocess.run([CTAGS, "--kinds-c++=f", "--fields=+ne", "--output-format=json", "--language-force=C++",
                          "-f", "-"] + paths, capture_output=True, text=True, check=True).stdout
    res = []
    for line in out.splitlines():
        t = json.loads(line)
        if t.get("kind") != "function" or "end" not in t or "__anon" in t["name"] or t.get("scopeKind") == "function":
            continue
        # Qualified by its namespaces and class, anonymous namespaces left out (their ctags names vary).
        scope = [s for s in t.get("scope", "").split("::") if s and not s.startswith("__anon")]
        res.append((t["path"], "::".join(scope + [t["name"]]), t["line"], t["end"] - t["line"] + 1))
    return res


def py_functions(paths):
    res = []
    for p in paths:
        tree = ast.parse(open(p).read(), p)
        stack = [(tree, "")]
        while stack:
            node, prefix = stack.pop()
            for child in ast.iter_child_nodes(node):
                if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    res.append((p, prefix + child.name, child.lineno, child.end_lineno - child.lineno + 1))
                    stack.append((child, prefix + child.name + "."))
                elif isinstance(child, ast.ClassDef):
                    stack.append((child, prefix + child.name + "."))
    return res


def files(root, patterns):
    return sorted({os.path.relpath(f, root) for pat in patterns for f in glob.glob(os.path.join(root, pat))})


def check(root, allow):
    cwd = os.getcwd()
    os.chdir(root)
    try:
        funcs = cpp_functions(files(root, CPP)) + py_functions(files(root, PY))
    finally:
        os.chdir(cwd)
    bad, seen = [], set()
    for path, name, line, n in funcs:
        key = f"{path}::{name}"
        if n <= LIMIT:
            continue
        entry = allow.get(key)
        if entry is None:
            bad.append(f"{path}:{line}: {name} is {n} lines (limit {LIMIT}): split it into named steps")
        elif n > entry["lines"]:
            bad.append(f"{path}:{line}: {name} grew to {n} lines (allowed {entry['lines']}, {entry['reason']})")
        seen.add(key)
    for key in sorted(set(allow) - seen):
        bad.append(f"{key}: listed in function_length_allow.json but not over {LIMIT} lines (any more): remove it")
    return bad, len(funcs)


def planted_refused():
    with tempfile.TemporaryDirectory() as tmp:
        os.makedirs(os.path.join(tmp, "apps/ssm"))
        os.makedirs(os.path.join(tmp, "tools"))
        body = lambda n: "".join(f"    x += {i};\n" for i in range(n - 3))
        with open(os.path.join(tmp, "apps/ssm/planted.cpp"), "w") as f:
            f.write("namespace ssm {\nint long_one(int x) {\n" + body(LIMIT + 1) + "    return x;\n}\n")
            f.write("int short_one(int x) {\n" + body(LIMIT) + "    return x;\n}\n}  // namespace ssm\n")
        with open(os.path.join(tmp, "tools/planted.py"), "w") as f:
            f.write("def long_one(x):\n" + "".join(f"    x += {i}\n" for i in range(LIMIT)) + "\n")
            f.write("def short_one(x):\n" + "".join(f"    x += {i}\n" for i in range(LIMIT - 2)) + "    return x\n")
        bad, _ = check(tmp, {})
        want = {"apps/ssm/planted.cpp:2: ssm::long_one is 61 lines", "tools/planted.py:1: long_one is 61 lines"}
        got = {b.split(" (limit")[0] for b in bad}
        if got != want:
            print(f"check_function_length: planted functions: expected exactly {sorted(want)}, got {sorted(got)}")
            return False
    return True


def main(root):
    if not planted_refused():
        return 1
    allow = json.load(open(os.path.join(root, "tests/audit/function_length_allow.json")))["functions"]
    bad, n = check(root, allow)
    for b in bad:
        print(b)
    print(f"check_function_length: {n} functions, {len(allow)} allowed over {LIMIT} lines, {len(bad)} problems "
          f"(planted functions of {LIMIT + 1} lines refused)")
    return 1 if bad or n == 0 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
