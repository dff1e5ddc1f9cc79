#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz) with clang in build-fuzz, replays
# their saved corpus, then fuzzes each for SECONDS (default 60), one at a
# time (one core). New corpus entries and any crash go to a temporary
# directory, never into the repository; its path is printed at the end. Ends
# with one line per target: executions, exec/s, coverage, features, corpus
# added, peak RSS, result. Exits 1 when any target crashed.
#   scripts/fuzz.sh [SECONDS] [TARGET…]
set -uo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
seconds=${1:-60}
shift || true
build="$top/build-fuzz"

# One line per target (tests/fuzz/fuzz_<name>.cpp, corpus/<name>, dict/<name>.dict).
all_targets=(
	detection_event
	detection_numbers
	parameters
	camera_response
	sim_scripts
	metrics
	soft_percentile
	exposure_stack
	buffer_path
	detection_focus
)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all_targets[@]}")

if [ ! -f "$build/build.ninja" ]; then
	CC=clang CXX=clang++ meson setup "$build" "$top" -Dfuzzing=true -Db_lundef=false \
		-Dbuildtype=debugoptimized -Dtools=false -Dexamples=false || exit 1
fi
# Only the fuzz targets: the rest of an instrumented build is not needed here.
ninja -C "$build" -j 2 $(printf 'tests/fuzz/fuzz_%s ' "${targets[@]}") || exit 1

# The saved corpus first: a regression must show before any fuzzing.
for t in "${targets[@]}"; do
	"$build/tests/fuzz/fuzz_$t" -runs=0 "$top/tests/fuzz/corpus/$t" >/dev/null 2>&1 ||
		{ echo "fuzz_$t: the saved corpus fails (run it by hand to see why)"; exit 1; }
done

out=$(mktemp -d "${TMPDIR:-/tmp}/ae-fuzz.XXXXXX")
status=0
summary=()
for t in "${targets[@]}"; do
	mkdir -p "$out/$t/new"
	dict=()
	[ -f "$top/tests/fuzz/dict/$t.dict" ] && dict=(-dict="$top/tests/fuzz/dict/$t.dict")
	# New entries go to the first directory; the repository's corpus is only read.
	"$build/tests/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
		-print_final_stats=1 -artifact_prefix="$out/$t/" "${dict[@]}" \
		"$out/$t/new" "$top/tests/fuzz/corpus/$t" >"$out/$t/log" 2>&1
	rc=$?
	log="$out/$t/log"
	last=$(grep -E '^#[0-9]+' "$log" | tail -n 1)
	cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
	ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
	execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
	rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log")
	added=$(sed -n 's/^stat::new_units_added: *//p' "$log")
	rss=$(sed -n 's/^stat::peak_rss_mb: *//p' "$log")
	result=ok
	if [ $rc -ne 0 ] || ls "$out/$t"/crash-* "$out/$t"/leak-* "$out/$t"/timeout-* \
		"$out/$t"/oom-* >/dev/null 2>&1; then
		result="FAILED (rc $rc, see $log)"
		status=1
	fi
	summary+=("$(printf '%-18s %10s execs %7s exec/s  cov %5s  ft %6s  +%s units  %s MB  %s' \
		"fuzz_$t" "${execs:-?}" "${rate:-?}" "${cov:-?}" "${ft:-?}" "${added:-?}" \
		"${rss:-?}" "$result")")
	echo "${summary[-1]}"
done

echo
echo "results and new corpus entries: $out"
printf '%s\n' "${summary[@]}"
exit $status
