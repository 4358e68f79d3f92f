#!/usr/bin/env python3
"""The source state of this checkout as JSON: commit, whether tracked files are
modified, and the SHA-256 of `git diff HEAD` (so results recorded by one run of
scripts/test.sh can be matched to the tree an evidence bundle describes).
Usage: source_state.py [--out FILE]"""
import hashlib
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def state():
    def git(*a):
        r = subprocess.run(["git", "-C", ROOT] + list(a), capture_output=True)
        return r.returncode, r.stdout
    rc, commit = git("rev-parse", "HEAD")
    if rc != 0:
        return {"commit": "unknown", "dirty": None, "diff_sha256": None}
    _, diff = git("diff", "HEAD", "--binary")
    _, status = git("status", "--porcelain", "--untracked-files=no")
    return {"commit": commit.decode().strip(), "dirty": bool(status.strip()),
            "modified_files": len(status.decode().splitlines()), "diff_sha256": hashlib.sha256(diff).hexdigest()}


if __name__ == "__main__":
    s = json.dumps(state(), sort_keys=True)
    if len(sys.argv) == 3 and sys.argv[1] == "--out":
        with open(sys.argv[2] + ".tmp", "w") as f:
            f.write(s + "\n")
        os.replace(sys.argv[2] + ".tmp", sys.argv[2])
    else:
        print(s)
