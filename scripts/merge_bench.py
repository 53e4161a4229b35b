#!/usr/bin/env python3
"""Merges every parts/*.json (flat objects) into one flat bench.json ("name": number)."""
import json
import math
import pathlib
import sys


def main() -> int:
    if len(sys.argv) != 3:
        print("usage: merge_bench.py PARTS_DIR OUT_JSON", file=sys.stderr)
        return 2
    parts = pathlib.Path(sys.argv[1])
    merged = {}
    for f in sorted(parts.glob("*.json")):
        try:
            data = json.loads(f.read_text())
        except (OSError, ValueError) as e:
            print(f"merge_bench: skipping {f}: {e}", file=sys.stderr)
            continue
        for k, v in data.items():
            if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v):
                merged[k] = v
    out = pathlib.Path(sys.argv[2])
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(merged, indent=2, sort_keys=True) + "\n")
    print(f"merge_bench: {len(merged)} figures -> {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
