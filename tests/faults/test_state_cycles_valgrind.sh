#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
#
# NULL <-> PLAYING cycles under valgrind memcheck (issue 6, item 3): no
# definite or indirect leak and no invalid access, with GLib's suppressions
# and those of gst-valgrind.supp next to this script (GStreamer's one-time
# allocations, each explained there).
#
#   test_state_cycles_valgrind.sh PROGRAM [CYCLES]
#
# Exit 77 (meson: skipped) when valgrind is not installed.
set -u
program=$1
cycles=${2:-200}
here=$(cd "$(dirname "$0")" && pwd)

command -v valgrind >/dev/null 2>&1 || { echo "SKIP: valgrind not installed"; exit 77; }

set -- --suppressions="$here/gst-valgrind.supp"
for supp in /usr/share/glib-2.0/valgrind/glib.supp /usr/share/gstreamer-1.0/gst.supp; do
	[ -r "$supp" ] && set -- "$@" --suppressions="$supp"
done

log=$(mktemp "${TMPDIR:-/tmp}/ae-valgrind.XXXXXX") || exit 1
# GLib's slice allocator would hide frees from valgrind; gc-friendly clears
# pointers so freed memory does not look reachable. valgrind runs one thread
# at a time; without --fair-sched the streaming thread of the unthrottled
# source could keep the lock while the main thread waited to stop the
# cycle: tens of thousands of frames and seconds a cycle, the run timing
# out or not by chance.
G_SLICE=always-malloc G_DEBUG=gc-friendly GST_DEBUG="${GST_DEBUG:-*:1}" \
	valgrind --tool=memcheck --fair-sched=yes --leak-check=full --show-leak-kinds=definite,indirect \
	--errors-for-leak-kinds=definite,indirect --error-exitcode=99 --num-callers=40 \
	--log-file="$log" "$@" "$program" "$cycles"
rc=$?
grep -E "ERROR SUMMARY|definitely lost|indirectly lost|possibly lost|still reachable|suppressed:" "$log"
if [ "$rc" != 0 ]; then
	echo "FAIL: exit $rc (99: valgrind found errors or leaks)"
	cat "$log"
fi
rm -f "$log"
exit $rc
