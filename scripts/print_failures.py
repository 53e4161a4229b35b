#!/usr/bin/env python3
"""Prints every failed/errored test case of the JUnit XML files under a directory, with the
first lines of its message, so that a CI log shows *why* a test failed, not just that it did."""
import os
import sys
import xml.etree.ElementTree as ET


def main(root):
    shown = 0
    for dirpath, _, files in os.walk(root):
        for f in sorted(files):
            if not f.endswith(".xml"):
                continue
            path = os.path.join(dirpath, f)
            try:
                tree = ET.parse(path)
            except ET.ParseError as e:
                print(f"FAILED {f}: unreadable result file ({e})")
                shown += 1
                continue
            for case in tree.iter("testcase"):
                for kind in ("failure", "error"):
                    for el in case.findall(kind):
                        text = (el.get("message") or "") + "\n" + (el.text or "")
                        lines = [l for l in text.strip().splitlines() if l.strip()][:12]
                        print(f"FAILED {f}: {case.get('classname', '')}.{case.get('name', '')} ({kind})")
                        for l in lines:
                            print(f"    {l[:300]}")
                        shown += 1
    return shown


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
