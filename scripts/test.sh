#!/usr/bin/env bash
# Builds (installing what is missing first) and runs every test, then the
# sanitizer runs (docs/reliability.md): the unit, element, simulator and
# Aravis tests under ASan+UBSan (build-asan/), the threading tests under TSan
# (build-tsan/). The last line is the count of test cases of all
# runs: "N passed, N failed".
#
#   scripts/test.sh [meson test arguments]
#
# With arguments (a test name, --suite ...) only the plain build runs them.
# AE_SANITIZERS="address thread" (the default) chooses the sanitizer runs;
# AE_SANITIZERS="" skips them.
set -uo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$top"

"$top/scripts/setup.sh" || { echo "setup failed"; echo "0 passed, 1 failed"; exit 1; }

if [ $# -gt 0 ]; then
  sanitizers=${AE_SANITIZERS-}
else
  sanitizers=${AE_SANITIZERS-address thread}
fi

# The tests that run threads: the actuation worker, property changes and
# upstream events from other threads while streaming (element), settings
# written from another thread while hdrsimsrc streams, a worker abandoned in
# a camera that does not answer (camera lifecycle). The Aravis test is not
# among them (docs/reliability.md says why).
tsan_tests=(test_autoexposure_element test_hdrsimsrc test_camera_lifecycle)
tsan_targets=(gst/libgstautoexposure.so tests/test_autoexposure_element tests/sim/test_hdrsimsrc
  tests/faults/test_camera_lifecycle)

# Runs meson test in build dir $1 with the remaining arguments; each Google
# Test binary also writes its cases as XML there, so cases are counted, not
# just executables.
run_tests() {
  local dir=$1
  shift
  rm -rf "$dir/test-results"
  mkdir -p "$dir/test-results"
  GTEST_OUTPUT="xml:$dir/test-results/" \
    meson test -C "$dir" --print-errorlogs --num-processes 2 "$@"
}

run_tests "$top/build" "$@"
status=$?

count_args=("$top/build/meson-logs/testlog.json" "$top/build/test-results")
jobs=${AE_BUILD_JOBS:-2}
for s in $sanitizers; do
  case $s in
    # The unit, element, simulator and Aravis tests; the closed loops (minutes
    # of simulated frames, slow under ASan, no code they alone reach) run once,
    # in the plain build.
    address) dir=build-asan; option=address,undefined; suffix=" [asan]"; targets=()
      tests=(--no-suite closedloop) ;;
    thread) dir=build-tsan; option=thread; suffix=" [tsan]"; targets=("${tsan_targets[@]}")
      tests=("${tsan_tests[@]}") ;;
    *) echo "test.sh: unknown sanitizer '$s' (address, thread)"; count_args+=(--failed "sanitizer $s"); continue ;;
  esac
  start=$(date +%s)
  # Lean: no tools or examples, only the targets the run needs.
  if [ ! -f "$dir/build.ninja" ]; then
    meson setup "$dir" -Db_sanitize="$option" --buildtype=debugoptimized \
      -Dtools=false -Dexamples=false >"$dir.setup.log" 2>&1 \
      || { cat "$dir.setup.log"; count_args+=(--failed "$dir: meson setup$suffix"); status=1; continue; }
  fi
  if ! ninja -C "$dir" -j "$jobs" "${targets[@]}"; then
    count_args+=(--failed "$dir: build$suffix")
    status=1
    continue
  fi
  rm -f "$dir/meson-logs/testlog.json"
  run_tests "$dir" --no-rebuild "${tests[@]}" || status=1
  count_args+=(--run "$dir/meson-logs/testlog.json" "$dir/test-results" "$suffix")
  echo "test.sh: $s sanitizer build and run took $(( $(date +%s) - start )) s"
done

python3 "$top/scripts/count_results.py" "${count_args[@]}"
count_status=$?
if [ $status -eq 0 ] && [ $count_status -ne 0 ]; then status=$count_status; fi
exit $status
