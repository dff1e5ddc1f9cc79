#!/usr/bin/env python3
"""Counts test cases from meson's testlog.json and Google Test XML files.

A Google Test binary contributes its cases; any other test (a script) counts
as one case. Prints the skipped tests with their reason and ends with the
line "N passed, N failed[, N skipped]". Exits 1 when anything failed.
"""
import glob
import json
import os
import sys
import xml.etree.ElementTree as ET


def gtest_cases(xml_dir):
    """Map of executable name -> (passed, failed, skipped) from gtest XML."""
    out = {}
    for path in glob.glob(os.path.join(xml_dir, "*.xml")):
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError:
            continue
        passed = failed = skipped = 0
        for case in root.iter("testcase"):
            if case.find("failure") is not None:
                failed += 1
            elif case.find("skipped") is not None or case.get("result") == "skipped":
                skipped += 1
            else:
                passed += 1
        out[os.path.splitext(os.path.basename(path))[0]] = (passed, failed, skipped)
    return out


def main():
    log, xml_dir = sys.argv[1], sys.argv[2]
    cases = gtest_cases(xml_dir)
    passed = failed = skipped = 0
    skips = []
    with open(log) as f:
        for line in f:
            t = json.loads(line)
            name = t["name"]
            result = t["result"]
            exe = os.path.basename(t.get("command", [""])[0])
            if exe in cases and result in ("OK", "FAIL"):
                p, fl, s = cases[exe]
                # A crash after some cases passed still counts as a failure.
                if result == "FAIL" and fl == 0:
                    fl = 1
                passed, failed, skipped = passed + p, failed + fl, skipped + s
            elif result == "OK":
                passed += 1
            elif result == "SKIP":
                skipped += 1
                reason = (t.get("stdout") or "").strip().splitlines()
                skips.append(f"{name}: {reason[-1] if reason else 'skipped'}")
            else:
                failed += 1
    for s in skips:
        print(f"skipped {s}")
    line = f"{passed} passed, {failed} failed"
    if skipped:
        line += f", {skipped} skipped"
    print(line)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
