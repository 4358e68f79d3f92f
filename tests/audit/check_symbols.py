#!/usr/bin/env python3
"""Verifies: REQ-KER-041
The kernel objects reference no allocation, exception,
RTTI or libm symbol. Every undefined symbol must be on a short allow list.
Usage: check_symbols.py OBJ..."""
import subprocess
import sys

FORBIDDEN = ("malloc", "calloc", "realloc", "free", "_Znwm", "_Znam", "_ZdlPv", "_ZdaPv",
             "__cxa_throw", "__cxa_allocate_exception", "__cxa_begin_catch", "__gxx_personality_v0",
             "_ZTI", "_ZTS", "__dynamic_cast", "sqrt", "printf", "abort", "__cxa_guard_acquire")
# The compiler may emit calls to these for struct copies and zeroing.
ALLOWED = {"memcpy", "memset", "memmove", "memcmp"}


def main(objs):
    if not objs:
        print("check_symbols: no objects given", file=sys.stderr)
        return 2
    bad = []
    defined = set()
    for obj in objs:
        out = subprocess.run(["nm", "--defined-only", "--format=posix", obj], check=True,
                             capture_output=True, text=True).stdout
        defined.update(line.split()[0] for line in out.splitlines() if line.strip())
    for obj in objs:
        out = subprocess.run(["nm", "-u", "--format=posix", obj], check=True,
                             capture_output=True, text=True).stdout
        for line in out.splitlines():
            sym = line.split()[0]
            if sym in ALLOWED or sym in defined:  # resolved inside the kernel
                continue
            reason = "forbidden" if any(sym.startswith(f) for f in FORBIDDEN) else "not on allow list"
            bad.append(f"{obj}: {sym} ({reason})")
    for b in bad:
        print(b)
    print(f"check_symbols: {len(objs)} objects, {len(bad)} bad undefined symbols")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
