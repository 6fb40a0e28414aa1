#!/usr/bin/env python3
"""Checks that a regenerated metrics.json only ADDS keys to an older one.

usage: metrics_additive.py OLD.json NEW.json [--allow KEY ...]

Both files are lists of rows (the reproduction's `metrics.json`). Rows are matched by
position (the order is fixed) and must agree on subject/controller/gains/lambda1/lambda2.
Every key of an old row must exist in the new row with a bit-identical value (compared as
the JSON text of the value, so 0.1 and 0.10000000000000001 differ), except the keys given
with --allow, whose changes are listed. Exit status 1 on any other difference.
"""
import json
import sys


def main(argv):
    if len(argv) < 3:
        print(__doc__)
        return 2
    allow = set(argv[argv.index("--allow") + 1:]) if "--allow" in argv else set()
    old = json.load(open(argv[1]), parse_float=str)
    new = json.load(open(argv[2]), parse_float=str)
    bad = 0
    if len(old) != len(new):
        print(f"row count {len(old)} -> {len(new)}")
        return 1
    added = set()
    for i, (o, n) in enumerate(zip(old, new)):
        ident = tuple(o.get(k) for k in ("subject", "controller", "gains", "lambda1", "lambda2"))
        for k, v in o.items():
            if k not in n:
                print(f"row {i} {ident}: key {k} removed")
                bad += 1
            elif json.dumps(n[k]) != json.dumps(v):
                if k in allow:
                    print(f"row {i} {ident}: {k} {v} -> {n[k]} (allowed)")
                else:
                    print(f"row {i} {ident}: {k} {v} -> {n[k]}")
                    bad += 1
        added |= set(n) - set(o)
    print(f"{len(old)} rows; keys added: {sorted(added)}; unexpected differences: {bad}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
