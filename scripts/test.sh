#!/usr/bin/env bash
# Builds (installing what is missing first) and runs every test. The last
# line is the count of test cases: "N passed, N failed".
set -uo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$top"

"$top/scripts/setup.sh" || { echo "setup failed"; echo "0 passed, 1 failed"; exit 1; }

results="$top/build/test-results"
rm -rf "$results"
mkdir -p "$results"
# Each Google Test binary also writes its cases as XML, so cases are counted,
# not just executables.
export GTEST_OUTPUT="xml:$results/"

meson test -C build --print-errorlogs --num-processes 2 "$@"
status=$?

python3 "$top/scripts/count_results.py" "$top/build/meson-logs/testlog.json" "$results"
count_status=$?
if [ $status -eq 0 ] && [ $count_status -ne 0 ]; then status=$count_status; fi
exit $status
