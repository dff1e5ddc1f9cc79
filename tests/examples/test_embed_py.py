#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""examples/embed.py as a user runs it (the system python3 with python3-gi
and python3-gst-1.0): every `autoexposure` message prints each field of
docs/elements.md's table with a value of its type; with --apriltag its
default pipeline prints each detection of the `apriltag` messages, its id
and four corners around the tag hdrsimsrc draws (which needs the GStreamer
Python overrides to read the GstValueList). Exit 0, else the failures.

    test_embed_py.py EMBED_PY
"""

import re
import subprocess
import sys

FIELDS = {
    "running-time": int, "frame": int, "algorithm": str, "exposure": float,
    "gain": float, "focus": float, "requested-exposure": float,
    "requested-gain": float, "requested-focus": float, "metric": float,
    "mean": float, "saturated": float, "state": str, "targets": int,
    "probe": ("true", "false"), "process-time": int, "control-delay": int,
    "delay-source": str, "settled": ("true", "false"),
}
STATES = ("searching", "converged", "locked", "probing")

failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
    return ok


def run(args):
    r = subprocess.run([sys.executable, sys.argv[1]] + args, capture_output=True,
                       text=True, timeout=120)
    check(r.returncode == 0, f"embed.py {args}: exit {r.returncode}\n{r.stderr}")
    return r.stdout.splitlines()


def fields_of(line):
    return dict(f.split("=", 1) for f in line.split()[1:])


def typed(value, kind):
    if isinstance(kind, tuple):
        return value in kind
    try:
        kind(value)
        return True
    except ValueError:
        return False


lines = [l for l in run(["hdrsimsrc num-buffers=5 ! autoexposure ! fakesink"])
         if l.startswith("autoexposure ")]
check(len(lines) == 5, f"{len(lines)} autoexposure lines, not 5")
for n, line in enumerate(lines):
    f = fields_of(line)
    for name, kind in FIELDS.items():
        check(name in f and typed(f[name], kind), f"field {name} in: {line}")
    check(f.get("frame") == str(n), f"frame {n} in: {line}")
    check(f.get("state") in STATES, f"state in: {line}")

# The tag: id 3, centred in 640x480, 0.3 of the height (144 px) with its
# white rim, so the black square found is 8/10 of that: 115 px wide.
out = run(["--apriltag"])
tags = [l for l in out if l.startswith("  tag ")]
messages = [l for l in out if l.startswith("apriltag frame=")]
check(len(messages) == 60, f"{len(messages)} apriltag messages, not 60")
check(any(l.startswith("autoexposure ") for l in out), "no autoexposure line with --apriltag")
check(len(tags) >= 30, f"only {len(tags)} detections in 60 frames")
corner = re.compile(r"\((-?[\d.]+),(-?[\d.]+)\)")
for line in tags:
    m = re.match(r"  tag id=(\d+) family=(\S+) corners=(.*)$", line)
    if not check(m, f"a detection line: {line}"):
        continue
    check(m.group(1) == "3" and m.group(2) == "tag36h11", f"id/family: {line}")
    xy = [(float(x), float(y)) for x, y in corner.findall(m.group(3))]
    if check(len(xy) == 4, f"four corners: {line}"):
        cx = sum(x for x, _ in xy) / 4
        cy = sum(y for _, y in xy) / 4
        check(abs(cx - 320) < 3 and abs(cy - 240) < 3, f"centre ({cx}, {cy}): {line}")
        check(all(abs(abs(x - cx) - 57.6) < 3 and abs(abs(y - cy) - 57.6) < 3 for x, y in xy),
              f"corners not a 115 px square around the centre: {line}")

for f in failures:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
