#!/usr/bin/env python3
"""Compares two reproduce outputs' claims.json: every number to a relative tolerance (default 1e-6,
absolute below 1e-12), every string and boolean exactly, except the tool's version. Prints each
difference; exit 0 when they agree, 1 when not, 2 on bad input.
Usage: python3 bench/perf/compare_claims.py A/claims.json B/claims.json [REL_TOL]"""
import json
import sys

IGNORED = {"tool_version"}


def walk(a, b, path, tol, out):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k in IGNORED:
                continue
            if k not in a or k not in b:
                out.append(f"{path}.{k}: only in {'B' if k not in a else 'A'}")
                continue
            walk(a[k], b[k], f"{path}.{k}", tol, out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: {len(a)} vs {len(b)} items")
        for i, (x, y) in enumerate(zip(a, b)):
            walk(x, y, f"{path}[{i}]", tol, out)
    elif isinstance(a, bool) or isinstance(b, bool) or not isinstance(a, (int, float)) or not isinstance(b, (int, float)):
        if a != b:
            out.append(f"{path}: {a!r} vs {b!r}")
    else:
        scale = max(abs(a), abs(b))
        if abs(a - b) > max(tol * scale, 1e-12):
            out.append(f"{path}: {a!r} vs {b!r} (relative {abs(a - b) / scale:.3g})")


def main():
    if len(sys.argv) not in (3, 4):
        print(__doc__, file=sys.stderr)
        return 2
    try:
        a = json.load(open(sys.argv[1]))
        b = json.load(open(sys.argv[2]))
        tol = float(sys.argv[3]) if len(sys.argv) == 4 else 1e-6
    except (OSError, ValueError) as e:
        print(f"compare_claims: {e}", file=sys.stderr)
        return 2
    out = []
    walk(a, b, "claims", tol, out)
    for line in out:
        print(line)
    print(f"compare_claims: {len(out)} difference(s) beyond {tol:g} relative")
    return 0 if not out else 1


if __name__ == "__main__":
    sys.exit(main())
