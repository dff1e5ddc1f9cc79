#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
#
# The camera stops answering (issue 6, item 3): the GigE Vision fake camera,
# over loopback inside a private network namespace, is killed by its PID
# while aravissrc streams from it through autoexposure. The client checks
# for an error from the pipeline and a shutdown to NULL, both bounded; this
# script checks the client neither crashed nor hung. Nothing outside the
# namespace ever sees a GVCP packet (see test_gige_fake_camera.sh).
#
#   test_gige_camera_killed.sh CLIENT
#
# CLIENT is ae_gige_fault_client. Exit 77 (meson: skipped) when the tools
# are not installed or network namespaces are not permitted here.
set -u

if [ $# -ne 1 ]; then
	echo "usage: $0 CLIENT" >&2
	exit 2
fi
client=$1

skip() {
	echo "SKIP: $*"
	exit 77
}

for tool in arv-fake-gv-camera-0.8 unshare ip timeout; do
	command -v "$tool" >/dev/null 2>&1 || skip "$tool not installed (arv-fake-gv-camera-0.8: package aravis-tools; unshare: util-linux; ip: iproute2)"
done
[ -x "$client" ] || { echo "client $client not built" >&2; exit 1; }

if unshare -n true 2>/dev/null; then
	set -- unshare -n
elif unshare -r -n true 2>/dev/null; then
	set -- unshare -r -n
else
	skip "cannot create a private network namespace (unshare -n not permitted)"
fi

camera_log=$(mktemp "${TMPDIR:-/tmp}/ae-fake-gv-camera.XXXXXX") || exit 1

# Inside the namespace: lo up, the camera on 127.0.0.1, the client given its
# PID (it kills it mid-stream); the camera is always ended by that PID.
"$@" sh -c '
	client=$1 camera_log=$2
	ip link set lo up || { echo "SKIP: cannot bring lo up in the namespace"; exit 77; }
	arv-fake-gv-camera-0.8 -i 127.0.0.1 >"$camera_log" 2>&1 &
	cam=$!
	stop_camera() {
		kill "$cam" 2>/dev/null
		wait "$cam" 2>/dev/null
	}
	trap "stop_camera" EXIT
	trap "stop_camera; trap - EXIT; exit 143" TERM INT
	timeout -k 5 120 "$client" 127.0.0.1 "$cam"
	rc=$?
	stop_camera
	trap - EXIT
	case $rc in
	124|137) echo "FAIL: client hung (timed out)"; rc=1 ;;
	0|1|2|77) ;;
	*) echo "FAIL: client crashed (exit $rc)"; rc=1 ;;
	esac
	exit $rc
' sh "$client" "$camera_log"
rc=$?

if [ "$rc" != 0 ] && [ "$rc" != 77 ] && [ -s "$camera_log" ]; then
	echo "--- arv-fake-gv-camera-0.8 output ---"
	cat "$camera_log"
fi
rm -f "$camera_log"
exit $rc
