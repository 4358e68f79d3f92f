#!/usr/bin/env python3
"""The proof checker's static refusals fire: runs `check_proofs.py --self-test`,
which plants one mutant per refusal (a name with two range hypotheses, a range
other than the kernel's, a too-small derived bound, a dropped hypothesis, a
reordered sum in the proof and in the kernel, an unrounded operation, another
margin, a dropped term) and requires each to be refused, and the unmutated tree
to pass.
Usage: test_proof_checker.py CHECK_PROOFS
Verifies: REQ-PRF-001"""
import subprocess
import sys

r = subprocess.run([sys.executable, sys.argv[1], "--self-test"], capture_output=True, text=True)
print(r.stdout + r.stderr)
sys.exit(r.returncode)
