#!/usr/bin/env python3
"""Counts test cases from meson's testlog.json and Google Test XML files.

    count_results.py LOG XML_DIR [--run LOG XML_DIR SUFFIX]... [--failed NAME]...

The first pair is the plain build's run; each --run adds the run of another
build (a sanitizer build), whose test names get SUFFIX ("[asan]"). --failed
counts a failure that has no test log (a build that did not build).

A Google Test binary contributes its cases; any other test (a script) counts
as one case. In the runs of another build, a test whose output holds a
sanitizer report fails even if it exited 0. Prints the skipped and failed
tests and ends with the line "N passed, N failed[, N skipped]". Exits 1 when
anything failed.
"""
import glob
import json
import os
import sys
import xml.etree.ElementTree as ET

# What ASan, LSan, UBSan and TSan print when they report.
SANITIZER_MARKERS = (
    "ERROR: AddressSanitizer",
    "ERROR: LeakSanitizer",
    "runtime error:",
    "SUMMARY: UndefinedBehaviorSanitizer",
    "WARNING: ThreadSanitizer",
    "ERROR: ThreadSanitizer",
)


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


def sanitizer_report(text):
    for marker in SANITIZER_MARKERS:
        if marker in text:
            return marker
    return None


def count_run(log, xml_dir, suffix, totals, skips, failures):
    cases = gtest_cases(xml_dir)
    with open(log) as f:
        for line in f:
            t = json.loads(line)
            name = t["name"] + suffix
            result = t["result"]
            output = (t.get("stdout") or "") + (t.get("stderr") or "")
            if suffix and result in ("OK", "SKIP"):
                marker = sanitizer_report(output)
                if marker:
                    failures.append(f"{name}: {marker} (exit code {t.get('returncode')})")
                    result = "SANITIZER"
            exe = os.path.basename(t.get("command", [""])[0])
            if exe in cases and result in ("OK", "FAIL", "SANITIZER"):
                p, fl, s = cases[exe]
                # A crash or a report after the cases passed still counts as a failure.
                if result != "OK" and fl == 0:
                    fl = 1
                totals[0] += p
                totals[1] += fl
                totals[2] += s
                if result == "FAIL":
                    failures.append(name)
            elif result == "OK":
                totals[0] += 1
            elif result == "SKIP":
                totals[2] += 1
                reason = output.strip().splitlines()
                skips.append(f"{name}: {reason[-1] if reason else 'skipped'}")
            else:
                totals[1] += 1
                if result != "SANITIZER":
                    failures.append(f"{name}: {result}")


def main(argv):
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    runs = [(argv[0], argv[1], "")]
    extra_failed = []
    rest = argv[2:]
    while rest:
        if rest[0] == "--run" and len(rest) >= 4:
            runs.append((rest[1], rest[2], rest[3]))
            rest = rest[4:]
        elif rest[0] == "--failed" and len(rest) >= 2:
            extra_failed.append(rest[1])
            rest = rest[2:]
        else:
            print(f"count_results: cannot read argument {rest[0]!r}", file=sys.stderr)
            return 2

    totals = [0, 0, 0]
    skips, failures = [], []
    for log, xml_dir, suffix in runs:
        if not os.path.exists(log):
            failures.append(f"{suffix or 'tests'}: no test log {os.path.basename(log)}")
            totals[1] += 1
            continue
        count_run(log, xml_dir, suffix, totals, skips, failures)
    for name in extra_failed:
        failures.append(name)
        totals[1] += 1

    for s in skips:
        print(f"skipped {s}")
    for f in failures:
        print(f"failed {f}")
    passed, failed, skipped = totals
    line = f"{passed} passed, {failed} failed"
    if skipped:
        line += f", {skipped} skipped"
    print(line)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
