#!/usr/bin/env python3
"""Verifies: REQ-CFG-001, REQ-CFG-002
The JSON Schema in spec/ is not fiction: every shipped configuration validates
against it, and every bad configuration whose expected error is structural
(unknown key, wrong type, unknown enum, missing key, range) fails it.
Usage: check_schema.py ROOT   (needs python3-jsonschema)"""
import glob
import json
import os
import sys

import jsonschema


def main(root):
    schema = json.load(open(os.path.join(root, "spec/cell_config.schema.json")))
    jsonschema.Draft202012Validator.check_schema(schema)
    v = jsonschema.Draft202012Validator(schema)
    bad = 0
    goods = sorted(glob.glob(os.path.join(root, "examples/**/*.json"), recursive=True))
    goods = [g for g in goods if json.load(open(g)).get("format") == "ssm-cell/1"]
    for g in goods:
        errs = list(v.iter_errors(json.load(open(g))))
        if errs:
            bad += 1
            print(f"{g}: schema rejects a shipped configuration: {errs[0].message}")
    structural = (": unknown key\n", "must be a number", "must be a string", "must be one of", "required key missing",
                  "must be <=", "must be >= 0", "must be > 0", "must be \"ssm-cell/1\"", "must be an object",
                  "give either s_p", "unknown keypoint set")
    checked = 0
    for b in sorted(glob.glob(os.path.join(root, "tests/data/bad_configs/*.json"))):
        expect = open(b[:-5] + ".expect").read()
        if not any(s in expect for s in structural):
            continue
        try:
            doc = json.load(open(b))
        except ValueError:
            continue
        checked += 1
        if not list(v.iter_errors(doc)):
            bad += 1
            print(f"{b}: schema accepts a configuration the loader refuses ({expect.strip()})")
    print(f"check_schema: {len(goods)} shipped configurations, {checked} structural bad ones, {bad} problems")
    return 1 if bad or not goods or checked < 10 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
