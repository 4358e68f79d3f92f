#!/usr/bin/env python3
"""The robustness suite: bad inputs for every reader, each with its expected outcome.

  robustness.py generate SSM   writes tests/robustness/cases.json from the bases
  robustness.py run SSM        runs every case of cases.json; exit 1 on any failure

A case names a target (which input, read by which command), an operation on
that input and the expected outcome:

  targets  cell (ssm matrix), frame (ssm monitor), session, intrinsics,
           calibration, openpose, joints (ssm lift of a session), simulation,
           truth (ssm replay of a simulated session), pairs (ssm calibrate),
           urdf (ssm matrix, compensate --cell and verify of a URDF cell:
           edits of tests/robustness/arm.urdf listed in URDF_EDITS)
  ops      duplicate   the object at `pointer` gets its first key twice
           unknown     the object at `pointer` gets the key "zz_unknown"
           type        the value at `pointer` is replaced by one of a wrong type
           fraction    the integer at `pointer` becomes a number with a fraction
           line_break  the string at `pointer` (a name, a path or a choice; not a
                       description) gets a line break at its end (REQ-INP-006)
           fifo, directory, dev_zero, dev_urandom, empty, not_json, deep,
           huge, trailing, nan   the whole input replaced
  outcome  files: exit 1, standard error names the file and the pointer (and
           the reason where one is expected), nothing written at --out;
           frame lines: exit 0, the decision is STOP with the FRAME fault and
           standard error names the line and the pointer.

The bases are the paper's scenario A cell, a frame line of it, a small
simulated session (ssm simulate, deterministic), its JSON-lines joint log and
a calibration pairs file. Each base is also run unchanged (control cases):
a suite whose base is refused proves nothing.
Verifies: REQ-INP-001, REQ-INP-002, REQ-INP-003, REQ-INP-004, REQ-INP-005, REQ-INP-006, REQ-ROB-007, REQ-CMP-005
"""
import concurrent.futures
import copy
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
CASES = os.path.join(HERE, "cases.json")
CELL = os.path.join(ROOT, "examples/paper/scenario_a.json")
PAIRS = os.path.join(HERE, "pairs.json")
SIM = ["simulate", "--script", "wrist", "--fps", "1", "--width", "160", "--height", "120", "--no-color"]
# Where a file target lives in the simulated session, and what reads it.
SESSION_FILES = {"session": "session.json", "intrinsics": "intrinsics.json", "calibration": "calibration.json",
                 "openpose": "keypoints/000000_keypoints.json", "joints": "joints.jsonl",
                 "simulation": "simulation.json"}
# URDF cases: an edit (old text, new text) of tests/robustness/arm.urdf, the
# reason the refusal must give, and the commands that must refuse it ("cell":
# ssm matrix, which builds the chain and hashes the meshes; "geometry": ssm
# compensate --cell, which samples the collision geometry; "coverage": ssm
# verify, whose coverage check samples it too). spec/urdf.md, REQ-ROB-007.
URDF = os.path.join(HERE, "arm.urdf")
URDF_CELL = os.path.join(HERE, "arm_cell.json")
SPHERE = '<sphere radius="0.05"/>'
BOX = '<collision><origin xyz="0 0 0.2"/><geometry><box size="0.1 0.1 0.4"/></geometry></collision>'
MESH = '<collision><geometry><mesh filename="cube.obj" scale="0.05 0.05 0.05"/></geometry></collision>'
FLANGE = '<joint name="flange"'
WRIST_LIMIT = '<axis xyz="1 0 0"/>'
BOTH = ["cell", "geometry"]
URDF_EDITS = {
    "two_parents": (FLANGE, '<joint name="second" type="fixed"><parent link="base"/><child link="hand"/></joint>' + FLANGE,
                    "link 'hand' has two parents: joint 'wrist' (from 'lower') and joint 'second' (from 'base')", BOTH),
    "cycle": ('<link name="tool"/>', '<link name="tool"/><link name="c1"/><link name="c2"/>'
              '<joint name="jc1" type="fixed"><parent link="c1"/><child link="c2"/></joint>'
              '<joint name="jc2" type="fixed"><parent link="c2"/><child link="c1"/></joint>', "the joints form a cycle", BOTH),
    "own_parent": ('<parent link="hand"/><child link="tool"/>', '<parent link="tool"/><child link="tool"/>',
                   "joint 'flange': link 'tool' is its own parent", BOTH),
    "undeclared_link": ('<child link="tool"/>', '<child link="nowhere"/>', "joint 'flange': link 'nowhere' is not declared", BOTH),
    "no_child": ('<child link="tool"/>', '', "joint 'flange': needs <parent link=...> and <child link=...>", BOTH),
    "mimic_missing": (WRIST_LIMIT, WRIST_LIMIT + '<mimic joint="nothere"/>', "joint 'wrist': mimics joint 'nothere', which does not exist", BOTH),
    "mimic_self": (WRIST_LIMIT, WRIST_LIMIT + '<mimic joint="wrist"/>', "joint 'wrist': mimics itself", BOTH),
    "mimic_no_joint": (WRIST_LIMIT, WRIST_LIMIT + '<mimic/>', "joint 'wrist': <mimic> without a joint", BOTH),
    "duplicate_link": ('<link name="tool"/>', '<link name="tool"/><link name="tool"/>', "link 'tool' declared twice", BOTH),
    "duplicate_joint": (FLANGE, '<joint name="flange" type="fixed"><parent link="base"/><child link="c"/></joint><link name="c"/>' + FLANGE,
                        "joint 'flange' declared twice", BOTH),
    "link_without_name": ('<link name="tool"/>', '<link name="tool"/><link/>', "a <link> without a name", BOTH),
    "joint_without_name": (FLANGE, '<joint type="fixed"><parent link="tool"/><child link="c"/></joint><link name="c"/>' + FLANGE,
                           "a <joint> without a name", BOTH),
    "two_robots": ("</robot>", '</robot>\n<robot name="second"/>', "more than one top-level element", BOTH),
    "root_not_robot": ('<?xml version="1.0"?>', '<?xml version="1.0"?>\n<model/>', "the root element is not <robot>", BOTH),
    "not_xml": ("</robot>", "", "not XML", BOTH),
    "capsule": (SPHERE, '<capsule radius="0.05" length="0.1"/>',
                "link 'lower': collision 2: geometry <capsule> is not a URDF shape (sphere, box, cylinder, mesh)", BOTH),
    "empty_geometry": (SPHERE, "", "link 'lower': collision 2: empty <geometry>", BOTH),
    "no_geometry": ('<geometry>' + SPHERE + '</geometry>', "", "link 'lower': collision 2: no <geometry>", BOTH),
    "two_geometries": ('<geometry>' + SPHERE + '</geometry>', '<geometry>' + SPHERE + '</geometry><geometry>' + SPHERE + '</geometry>',
                       "link 'lower': collision 2: more than one <geometry>", BOTH),
    "two_shapes": (SPHERE, SPHERE + SPHERE, "link 'lower': collision 2: <geometry> with more than one shape", BOTH),
    "sphere_zero": (SPHERE, '<sphere radius="0"/>', "<sphere> radius '0' must be positive", BOTH),
    "sphere_negative": (SPHERE, '<sphere radius="-0.05"/>', "<sphere> radius '-0.05' must be positive", BOTH),
    "sphere_nan": (SPHERE, '<sphere radius="nan"/>', "<sphere> radius 'nan' is not 1 finite number", BOTH),
    "sphere_inf": (SPHERE, '<sphere radius="inf"/>', "<sphere> radius 'inf' is not 1 finite number", BOTH),
    "sphere_text": (SPHERE, '<sphere radius="0.05m"/>', "<sphere> radius '0.05m' is not 1 finite number", BOTH),
    "sphere_no_radius": (SPHERE, '<sphere/>', "<sphere> without 'radius'", BOTH),
    "box_zero": ('size="0.1 0.1 0.4"/></geometry></collision>', 'size="0.1 0 0.4"/></geometry></collision>',
                 "link 'upper': collision 1: <box> size '0.1 0 0.4' must be positive", BOTH),
    "box_two_values": ('size="0.1 0.1 0.4"/></geometry></collision>', 'size="0.1 0.1"/></geometry></collision>',
                       "<box> size '0.1 0.1' is not 3 finite numbers", BOTH),
    "box_four_values": ('size="0.1 0.1 0.4"/></geometry></collision>', 'size="0.1 0.1 0.4 1"/></geometry></collision>',
                        "<box> size '0.1 0.1 0.4 1' is not 3 finite numbers", BOTH),
    "cylinder_no_length": ('<cylinder radius="0.04" length="0.3"/></geometry></collision>', '<cylinder radius="0.04"/></geometry></collision>',
                           "<cylinder> without 'length'", BOTH),
    "cylinder_negative": ('<cylinder radius="0.04" length="0.3"/></geometry></collision>',
                          '<cylinder radius="-0.04" length="0.3"/></geometry></collision>', "<cylinder> radius '-0.04' must be positive", BOTH),
    "mesh_scale_zero": (MESH, MESH.replace('scale="0.05 0.05 0.05"', 'scale="0.05 0 0.05"'),
                        "link 'hand': collision 1: <mesh> scale '0.05 0 0.05' must be positive", BOTH),
    "mesh_scale_negative": (MESH, MESH.replace('scale="0.05 0.05 0.05"', 'scale="-0.05 0.05 0.05"'),
                            "<mesh> scale '-0.05 0.05 0.05' must be positive", BOTH),
    "mesh_scale_nan": (MESH, MESH.replace('scale="0.05 0.05 0.05"', 'scale="nan 0.05 0.05"'),
                       "<mesh> scale 'nan 0.05 0.05' is not 3 finite numbers", BOTH),
    "mesh_scale_one_value": (MESH, MESH.replace('scale="0.05 0.05 0.05"', 'scale="0.05"'),
                             "<mesh> scale '0.05' is not 3 finite numbers", BOTH),
    "mesh_no_filename": (MESH, MESH.replace('filename="cube.obj" ', ''), "link 'hand': collision 1: <mesh> without a filename", BOTH),
    "mesh_missing_file": (MESH, MESH.replace('cube.obj', 'nothere.obj'), "link 'hand': mesh 'nothere.obj' not found", BOTH),
    "mesh_fifo": (MESH, MESH.replace('cube.obj', 'pipe.obj'), "is a FIFO, not a regular file", BOTH),
    "mesh_directory": (MESH, MESH.replace('cube.obj', 'folder.obj'), "is a directory, not a regular file", BOTH),
    "mesh_no_faces": (MESH, MESH.replace('cube.obj', 'flat.obj'), "flat.obj: no faces", ["geometry", "coverage"]),
    "mesh_unknown_format": (MESH, MESH.replace('cube.obj', 'cube.dae'), "mesh format '.dae' is not read", ["geometry"]),
    "visual_without_collision": (MESH, "", "link 'hand' moves with joint 'wrist' and has visual geometry but no <collision>",
                                 ["geometry", "coverage"]),
    # Not UTF-8 text (spec/urdf.md rule 0): TinyXML read past the end at a cut sequence.
    "nul_byte": ('<link name="tool"/>', '<link name="to\0ol"/>', "is a NUL", BOTH),
    "utf8_cut": ('<link name="tool"/>', '<link name="tool\udceb"/>', "does not start a well-formed UTF-8 sequence", BOTH),
    "utf8_surrogate": ('<link name="tool"/>', '<link name="tool\udced\udca0\udc80"/>',
                       "does not start a well-formed UTF-8 sequence", BOTH),
    # A control character in an attribute value, also as a character reference
    # (names are quoted in messages, one line each: found by fuzz_urdf).
    "control_in_name": ('<link name="tool"/>', '<link name="to\x05ol"/>',
                        "<link> name 'to\\x05ol': a control character (0x05) in an attribute value", BOTH),
    "newline_reference_in_name": ('<link name="tool"/>', '<link name="to&#10;ol"/>',
                                  "<link> name 'to\\x0aol': a control character (0x0a) in an attribute value", BOTH),
    # ... and in an element or attribute name (TinyXML takes DEL into a name; found by fuzz_urdf).
    "control_in_attribute_name": ('<link name="tool"/>', '<link na\x7fme="tool"/>',
                                  "<link> attribute 'na\\x7fme': a control character (0x7f) in an attribute name",
                                  BOTH),
    "control_in_element_name": ('<link name="tool"/>', '<link name="tool"/><li\x7fnk name="x"/>',
                                "element <li\\x7fnk>: a control character (0x7f) in an element name", BOTH),
    "nan_origin": ('<origin xyz="0.35 0 0"/>', '<origin xyz="nan 0 0"/>', "not a valid URDF (liburdfdom:", BOTH),
    "ball_joint": ('<joint name="wrist" type="revolute">', '<joint name="wrist" type="ball">', "not a valid URDF (liburdfdom:", BOTH),
    "floating_joint": ('<joint name="wrist" type="revolute">', '<joint name="wrist" type="floating">',
                       "joint 'wrist': unsupported type", BOTH),
    "no_limit": ('<limit lower="-1.5" upper="1.5" effort="1" velocity="1"/>\n  </joint>\n  <joint name="flange"',
                 '\n  </joint>\n  <joint name="flange"', "not a valid URDF (liburdfdom:", BOTH),
    # Each value the whole of a decimal (REQ-INP-005), named; liburdfdom also drops the first (not a valid float).
    "sphere_hex": (SPHERE, '<sphere radius="0x1p-4"/>', "<sphere> radius '0x1p-4' is not 1 finite number", BOTH),
    "box_cut_exponent": ('size="0.1 0.1 0.4"/></geometry></collision>', 'size="0.1 0.1 0.4e"/></geometry></collision>',
                         "<box> size '0.1 0.1 0.4e' is not 3 finite numbers", BOTH),
}
# A special file as a mesh is refused naming the mesh (not the URDF).
URDF_NAMED = {"mesh_fifo": "pipe.obj", "mesh_directory": "folder.obj"}
URDF_WHOLE = ["fifo", "directory", "dev_zero", "dev_urandom", "empty", "huge"]
URDF_REASONS = {"fifo": "is a FIFO, not a regular file", "directory": "is a directory, not a regular file",
                "dev_zero": "is a character device", "dev_urandom": "is a character device", "empty": "not XML",
                "huge": "larger than"}
# Integers of the bases (a fraction there must be refused, never truncated).
INTEGERS = {"session": ["/lift/window", "/lift/min_valid"], "openpose": ["/people/0/person_id/0"],
            "simulation": ["/seed", "/width", "/height"], "intrinsics": ["/width", "/height"]}
WHOLE = ["fifo", "directory", "dev_zero", "dev_urandom", "empty", "not_json", "deep", "huge", "trailing", "nan"]
TEXT_TARGETS = ("cell", "session", "intrinsics", "calibration", "openpose", "simulation", "pairs")


def esc(k):
    return k.replace("~", "~0").replace("/", "~1")


def walk(v, ptr=""):
    """Every (pointer, value) of a JSON document, depth first."""
    yield ptr, v
    if isinstance(v, dict):
        for k, x in v.items():
            yield from walk(x, ptr + "/" + esc(k))
    elif isinstance(v, list):
        for i, x in enumerate(v):
            yield from walk(x, ptr + "/" + str(i))


def at(doc, ptr):
    for part in [p for p in ptr.split("/")[1:]] if ptr else []:
        part = part.replace("~1", "/").replace("~0", "~")
        doc = doc[int(part)] if isinstance(doc, list) else doc[part]
    return doc


def dumps_with(v, ptr, op, here=""):
    """JSON text of v; at `ptr`, the object gets a duplicate or an unknown key."""
    if isinstance(v, dict):
        items = [json.dumps(k) + ":" + dumps_with(x, ptr, op, here + "/" + esc(k)) for k, x in v.items()]
        if here == ptr and op == "duplicate":
            k0 = next(iter(v))
            items.append(json.dumps(k0) + ":" + json.dumps(v[k0]))
        if here == ptr and op == "unknown":
            items.append('"zz_unknown":1')
        return "{" + ",".join(items) + "}"
    if isinstance(v, list):
        return "[" + ",".join(dumps_with(x, ptr, op, here + "/" + str(i)) for i, x in enumerate(v)) + "]"
    return json.dumps(v)


def wrong(v):
    if isinstance(v, bool):
        return "true"
    if isinstance(v, (int, float)):
        return "not a number"
    if isinstance(v, str):
        return 12345
    if isinstance(v, list):
        return {"not": "a list"}
    if isinstance(v, dict):
        return [1, 2, 3]
    return "null?"


def mutate(doc, case):
    """The mutated text of a JSON document."""
    op, ptr = case["op"], case.get("pointer", "")
    if op in ("duplicate", "unknown"):
        return dumps_with(doc, ptr, op)
    d = copy.deepcopy(doc)
    parent_ptr, _, last = ptr.rpartition("/")
    parent = at(d, parent_ptr)
    key = int(last) if isinstance(parent, list) else last.replace("~1", "/").replace("~0", "~")
    if op == "type":
        parent[key] = wrong(parent[key])
    elif op == "fraction":
        parent[key] = parent[key] + 0.5
    elif op == "line_break":
        parent[key] = parent[key] + "\n"
    return json.dumps(d)


# ---------------------------------------------------------------- the bases

def sh(cmd, cwd=None, timeout=60):
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, errors="replace", timeout=timeout)


def make_session(ssm, dest):
    r = sh([ssm] + SIM + ["--out", dest])
    if r.returncode != 0:
        raise SystemExit("robustness: ssm simulate failed: " + r.stderr)
    # The JSON-lines form of the joint log, named by session.json.
    lines = open(os.path.join(dest, "joints.csv")).read().split("\n")
    head = lines[0].split(",")
    with open(os.path.join(dest, "joints.jsonl"), "w") as f:
        for line in lines[1:]:
            if line.strip():
                cells = line.split(",")
                f.write(json.dumps({"t": float(cells[0]), "joints": {h: float(c) for h, c in zip(head[1:], cells[1:])}}) + "\n")
    s = json.load(open(os.path.join(dest, "session.json")))
    s["joints"] = "joints.jsonl"
    s["frames"] = s["frames"][:3]  # three frames are enough, and keep each case fast
    truth = open(os.path.join(dest, "ground_truth.jsonl")).read().split("\n")[:3]
    with open(os.path.join(dest, "ground_truth.jsonl"), "w") as f:
        f.write("\n".join(truth) + "\n")
    with open(os.path.join(dest, "session.json"), "w") as f:
        json.dump(s, f, indent=1)


def frame_base(ssm, session):
    r = sh([ssm, "lift", session])
    if r.returncode != 0:
        raise SystemExit("robustness: ssm lift of the base session failed: " + r.stderr)
    return json.loads(r.stdout.splitlines()[0])


def bases(ssm, work):
    session = os.path.join(work, "session")
    make_session(ssm, session)
    out = {"cell": json.load(open(CELL)), "pairs": json.load(open(PAIRS)), "frame": frame_base(ssm, session)}
    for t, f in SESSION_FILES.items():
        if f.endswith(".jsonl"):
            out[t] = json.loads(open(os.path.join(session, f)).readline())
        else:
            out[t] = json.load(open(os.path.join(session, f)))
    return out, session


# ---------------------------------------------------------------- generate

def generate(ssm):
    work = tempfile.mkdtemp(prefix="ssm_robust_gen_")
    try:
        docs, _ = bases(ssm, work)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    cases = []
    for target, doc in docs.items():
        cases.append({"target": target, "op": "control"})
        leaves = 0
        for ptr, v in walk(doc):
            if isinstance(v, dict) and v:
                k0 = esc(next(iter(v)))
                cases.append({"target": target, "op": "duplicate", "pointer": ptr,
                              "expect_pointer": ptr + "/" + k0, "expect_reason": "duplicate key"})
                unknown = {"target": target, "op": "unknown", "pointer": ptr, "expect_pointer": ptr + "/zz_unknown"}
                if target == "joints" and ptr == "/joints":
                    del unknown["expect_pointer"]  # joint names are free: the first line defines them
                cases.append(unknown)
            elif ptr and not isinstance(v, (dict, list)):
                # Every leaf of small documents; a spread of the long keypoint arrays.
                leaves += 1
                if target in ("openpose",) and "/pose_keypoints_2d/" in ptr and int(ptr.rsplit("/", 1)[1]) % 7:
                    continue
                if target == "frame" and ptr.count("/") >= 4 and leaves % 5:
                    continue
                cases.append({"target": target, "op": "type", "pointer": ptr, "expect_pointer": ptr})
                if isinstance(v, str) and not ptr.endswith("/description"):
                    cases.append({"target": target, "op": "line_break", "pointer": ptr, "expect_pointer": ptr})
        for ptr in INTEGERS.get(target, []):
            cases.append({"target": target, "op": "fraction", "pointer": ptr, "expect_pointer": ptr,
                          "expect_reason": "must be a whole number" if target == "intrinsics" else "must be an integer"})
        if target != "joints":
            for op in WHOLE:
                if target == "frame" and op in ("fifo", "directory", "dev_zero", "dev_urandom"):
                    continue  # the frames file of ssm monitor: below, as a file
                cases.append({"target": target, "op": op})
    cases.append({"target": "urdf", "op": "control"})
    for op, (_, _, reason, _) in URDF_EDITS.items():
        cases.append({"target": "urdf", "op": op, "expect_reason": reason})
    for op in URDF_WHOLE:
        cases.append({"target": "urdf", "op": op, "expect_reason": URDF_REASONS[op]})
    for op in ("fifo", "directory", "dev_zero", "dev_urandom"):
        cases.append({"target": "frames_file", "op": op})
        cases.append({"target": "joints", "op": op})
        cases.append({"target": "truth", "op": op})
    for k, c in enumerate(cases):
        c["id"] = f"{k:04d}-{c['target']}-{c['op']}" + (c.get("pointer", "").replace("/", "_") if c.get("pointer") else "")
    with open(CASES + ".tmp", "w") as f:
        f.write('{"comment": "Generated by tests/robustness/robustness.py generate; see its docstring.",\n "cases": [\n')
        f.write(",\n".join("  " + json.dumps(c, sort_keys=True) for c in cases))
        f.write("\n ]}\n")
    os.replace(CASES + ".tmp", CASES)
    print(f"robustness: {len(cases)} cases written to {os.path.relpath(CASES, ROOT)}")
    return 0


# ---------------------------------------------------------------- run

REASONS = {"fifo": "is a FIFO, not a regular file", "directory": "is a directory, not a regular file",
           "dev_zero": "is a character device", "dev_urandom": "is a character device",
           "empty": "not valid JSON", "not_json": "not valid JSON", "deep": "nested deeper than",
           "huge": "larger than", "trailing": "not valid JSON", "nan": "not valid JSON"}


def whole_text(op):
    return {"empty": "", "not_json": "{", "deep": "[" * 100000 + "]" * 100000, "huge": " " * (17 << 20) + "{}",
            "trailing": '{"a":1} x', "nan": '{"a":NaN}'}[op]


def place(path, op, text=None):
    """Writes the case's input at path (a special file for the whole-file ops)."""
    if os.path.lexists(path):
        if os.path.isdir(path) and not os.path.islink(path):
            shutil.rmtree(path)
        else:
            os.remove(path)
    if op == "fifo":
        os.mkfifo(path)
    elif op == "directory":
        os.makedirs(path)
    elif op == "dev_zero":
        os.symlink("/dev/zero", path)
    elif op == "dev_urandom":
        os.symlink("/dev/urandom", path)
    else:
        with open(path, "w", errors="surrogateescape") as f:  # a lone surrogate is a raw byte
            f.write(text)


def run_urdf(ssm, case, d):
    """A URDF case: the base cell beside an edited (or special) arm.urdf; each
    command the case names must refuse it, naming the URDF and the reason."""
    op = case["op"]
    for f in (URDF_CELL, os.path.join(HERE, "cube.obj")):
        shutil.copy(f, d)
    with open(os.path.join(d, "flat.obj"), "w") as f:
        f.write("# vertices and no face\nv 0 0 0\nv 1 0 0\nv 0 1 0\n")
    shutil.copy(os.path.join(HERE, "cube.obj"), os.path.join(d, "cube.dae"))
    os.mkfifo(os.path.join(d, "pipe.obj"))
    os.makedirs(os.path.join(d, "folder.obj"))
    base = open(URDF).read()
    path, cell = os.path.join(d, "arm.urdf"), os.path.join(d, "arm_cell.json")
    if op == "control":
        text, commands = base, ["cell", "geometry", "coverage"]
    elif op in URDF_EDITS:
        old, new, _, commands = URDF_EDITS[op]
        if base.count(old) != 1:
            return f"the edit's text occurs {base.count(old)} times in arm.urdf"
        text = base.replace(old, new)
    else:
        text, commands = {"empty": "", "huge": " " * (17 << 20) + base}.get(op), BOTH
    place(path, op, text)
    out = os.path.join(d, "out")
    argv = {"cell": [ssm, "matrix", cell],
            "geometry": [ssm, "compensate", "--cell", cell, "--poses", "5", "--density", "coarse", "--out", out],
            "coverage": [ssm, "verify", cell, "--cases", "20"]}
    for c in commands:
        try:
            r = sh(argv[c], timeout=60)
        except subprocess.TimeoutExpired:
            return f"{c}: no answer within 60 s"
        err = r.stderr + (r.stdout if c == "coverage" else "")
        if op == "control":
            if r.returncode != 0:
                return f"{c}: the unchanged base is refused: exit {r.returncode}: {err.strip()[-300:]}"
            continue
        if r.returncode != 1:
            return f"{c}: exit {r.returncode}, expected 1: {err.strip()[-300:]}"
        if "Traceback" in err or "terminate called" in err or "AddressSanitizer" in err or " at line " in err:
            return f"{c}: crash or raw library text: {err.strip()[-300:]}"
        named = os.path.join(d, URDF_NAMED[op]) if op in URDF_NAMED else path
        if named not in err or case["expect_reason"] not in err:
            return f"{c}: the message does not name {named} and {case['expect_reason']!r}: {err.strip()[-400:]}"
        if os.path.exists(out):
            return f"{c}: a refused run left its output"
    return None


def run_case(ssm, case, docs, session0, work):
    d = os.path.join(work, case["id"])
    os.makedirs(d)
    t, op = case["target"], case["op"]
    if t == "urdf":
        return run_urdf(ssm, case, d)
    text = None
    if op not in ("fifo", "directory", "dev_zero", "dev_urandom"):
        if op == "control":
            text = json.dumps(docs[t]) if t in docs else None
        elif op in REASONS:
            text = whole_text(op)
        else:
            try:
                text = mutate(docs[t], case)
            except (KeyError, IndexError, TypeError) as ex:
                return f"pointer {case.get('pointer')} not in the base ({ex!r})"
    out = os.path.join(d, "out")
    if t in SESSION_FILES or t == "truth":
        session = os.path.join(d, "session")
        shutil.copytree(session0, session, symlinks=True)
        rel = SESSION_FILES.get(t, "ground_truth.jsonl")
        path = os.path.join(session, rel)
        if t == "joints" and text is not None:
            rest = open(path).read().split("\n", 1)[1]
            text = text + "\n" + rest
        if text is not None or op != "control":
            place(path, op, text)
        if t in ("simulation", "truth"):
            cmd = [ssm, "replay", session, "--config", CELL, "--out", out]
        else:
            cmd = [ssm, "lift", session, "--out", out]
    elif t == "frames_file":
        return run_stream(ssm, case, docs, d)
    elif t == "frame":
        path = os.path.join(d, "frames.jsonl")
        place(path, op, (text if text is not None else json.dumps(docs["frame"])) + "\n")
        cmd = [ssm, "monitor", CELL, path]
    else:
        path = os.path.join(d, "input.json")
        place(path, op, text)
        cmd = [ssm, "matrix", path] if t == "cell" else [ssm, "calibrate", path, "--out", out]
    try:
        r = sh(cmd, timeout=60)
    except subprocess.TimeoutExpired:
        return "no answer within 60 s"
    err = r.stderr
    if op == "control":
        if r.returncode != 0 or (t == "frame" and '"FRAME"' in r.stdout):
            return f"the unchanged base is refused: exit {r.returncode}: {err.strip()[-300:]}"
        return None
    if t == "frame" and op not in REASONS:
        line = r.stdout.splitlines()[:1]
        dec = json.loads(line[0]) if line else {}
        if r.returncode != 0 or dec.get("mode") != "STOP" or "FRAME" not in dec.get("faults", []):
            return f"not a STOP with FRAME: exit {r.returncode}, {r.stdout.strip()[:300]}"
        want = "line 1: " + case["expect_pointer"]
        if want not in err:
            return f"standard error does not name {want!r}: {err.strip()[:300]}"
        if case.get("expect_reason") and case["expect_reason"] not in err:
            return f"standard error does not say {case['expect_reason']!r}: {err.strip()[:300]}"
        return None
    if t == "frame":  # a whole frame line replaced: a bad frame, STOP
        dec = json.loads(r.stdout.splitlines()[0]) if r.stdout.strip() else {}
        if dec.get("mode") != "STOP" or "FRAME" not in dec.get("faults", []):
            return f"not a STOP with FRAME: exit {r.returncode}, {r.stdout.strip()[:200]} {err.strip()[:200]}"
        return None
    if r.returncode == 0:
        return f"accepted (exit 0): {r.stdout.strip()[:200]}"
    if r.returncode != 1 and not (t == "frames_file" and r.returncode == 2):
        return f"exit {r.returncode}, expected 1: {err.strip()[-300:]}"
    if "Traceback" in err or "[json.exception" in err or "terminate called" in err or "AddressSanitizer" in err:
        return f"crash or raw library text: {err.strip()[-300:]}"
    shown = path if t not in ("frames_file",) else os.path.basename(path)
    if shown not in err:
        return f"standard error does not name the file {shown}: {err.strip()[-300:]}"
    if op in REASONS and REASONS[op] not in err:
        return f"standard error does not say {REASONS[op]!r}: {err.strip()[-300:]}"
    # FILE: POINTER, or FILE:LINE: POINTER for a file of JSON lines.
    if case.get("expect_pointer") and not re.search(re.escape(path) + r"(:\d+)?: " + re.escape(case["expect_pointer"]) + r"(:|$)", err, re.M):
        return f"standard error does not name {path}: {case['expect_pointer']}: {err.strip()[-300:]}"
    if case.get("expect_reason") and case["expect_reason"] not in err:
        return f"standard error does not say {case['expect_reason']!r}: {err.strip()[-300:]}"
    if os.path.exists(out):
        return "a refused run left its output " + out
    return None


def run_stream(ssm, case, docs, d):
    """ssm monitor on a special FRAMES: a directory is refused (exit 2); a FIFO
    is read once its writer comes; /dev/zero (no line ever) and /dev/urandom
    (garbage lines) never make it go quiet: STOP decisions keep coming."""
    op = case["op"]
    path = os.path.join(d, "frames")
    place(path, op)
    if op == "directory":
        r = sh([ssm, "monitor", CELL, path], timeout=20)
        if r.returncode != 2 or f"{path}: is a directory" not in r.stderr:
            return f"directory as FRAMES: exit {r.returncode}: {r.stderr.strip()[-200:]}"
        return None
    p = subprocess.Popen([ssm, "monitor", CELL, path, "--deadline", "200"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, errors="replace")
    if op == "fifo":
        with open(path, "w") as w:  # the writer: one good frame, then the end
            w.write(json.dumps(docs["frame"]) + "\n")
        try:
            so, se = p.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            p.kill()
            return "FIFO: no end after its writer closed"
        dec = [json.loads(x) for x in so.splitlines()]
        if p.returncode != 0 or len(dec) != 2 or "FRAME" in dec[0]["faults"] or dec[1].get("problem") != "end of input":
            return f"FIFO: exit {p.returncode}, {so.strip()[:300]} {se.strip()[-200:]}"
        return None
    import time
    time.sleep(2.0)
    p.kill()
    so, se = p.communicate()
    dec = [json.loads(x) for x in so.splitlines() if x.strip()]
    if len(dec) < 3 or any(x["mode"] != "STOP" for x in dec):
        return f"{op}: {len(dec)} decisions in 2 s, all STOP expected: {so.strip()[:300]}"
    if op == "dev_zero" and "line longer than 1048576 bytes" not in dec[0].get("problem", ""):
        return f"/dev/zero: the first decision does not name the over-long line: {dec[0]}"
    return None


def run(ssm):
    cases = json.load(open(CASES))["cases"]
    work = tempfile.mkdtemp(prefix="ssm_robust_")
    failures = []
    try:
        docs, session0 = bases(ssm, work)
        print(f"robustness: {len(cases)} cases", flush=True)
        with concurrent.futures.ThreadPoolExecutor(max_workers=max(2, os.cpu_count() or 2)) as pool:
            futs = {pool.submit(run_case, ssm, c, docs, session0, work): c for c in cases}
            done = 0
            for f in concurrent.futures.as_completed(futs):
                c = futs[f]
                done += 1
                try:
                    why = f.result()
                except Exception as ex:  # a harness error is a failure too
                    why = f"harness: {ex!r}"
                if why:
                    failures.append((c["id"], why))
                if done % 100 == 0:
                    print(f"robustness: {done}/{len(cases)}", flush=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    for cid, why in sorted(failures):
        print(f"FAIL {cid}: {why}")
    by = {}
    for c in cases:
        by[c["target"]] = by.get(c["target"], 0) + 1
    print("robustness: " + ", ".join(f"{k} {v}" for k, v in sorted(by.items())))
    print(f"robustness: {len(cases) - len(failures)} of {len(cases)} cases behave as expected")
    if len(cases) < 300:
        print("robustness: fewer than 300 cases")
        return 1
    return 1 if failures else 0


if __name__ == "__main__":
    if len(sys.argv) != 3 or sys.argv[1] not in ("generate", "run"):
        print(__doc__)
        sys.exit(2)
    sys.exit(generate(sys.argv[2]) if sys.argv[1] == "generate" else run(sys.argv[2]))
