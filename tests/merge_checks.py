#!/usr/bin/env python3
"""Merging happened, and across ranks: run.json figures of the merge runs.

    tests/merge_checks.py MIN_MERGED RUN_DIR...

Every RUN_DIR's run.json must report particles_merged >= MIN_MERGED, and a
run on more than one rank must report merges_across_ranks >= 1 (a merge
whose siblings were owned by different ranks), so that the bitwise
comparison of the runs covers the cross-rank path.
"""
import json
import os
import sys


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    need = int(sys.argv[1])
    ok = True
    for d in sys.argv[2:]:
        with open(os.path.join(d, "run.json")) as f:
            r = json.load(f)
        merged, across, ranks = r["particles_merged"], r["merges_across_ranks"], r["ranks"]
        print(f"{d}: {ranks} rank(s), {merged} merged, {across} across ranks, {r['merge_waves']} waves")
        if merged < need:
            print(f"  FAIL: particles_merged {merged} < {need}")
            ok = False
        if ranks > 1 and across < 1:
            print("  FAIL: no merge across ranks")
            ok = False
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
