#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
#
# Closed loop against the GigE Vision fake camera, over loopback inside a
# private network namespace: nothing outside the namespace ever sees a GVCP
# packet, and the namespace has no interface but lo, so even an Aravis
# discovery broadcast could not leave it.
#
#   test_gige_fake_camera.sh CLIENT START_EXPOSURE_US
#
# CLIENT is ae_gige_client. Exit 77 (meson: skipped) when the tools are not
# installed or network namespaces are not permitted here.
set -u

if [ $# -ne 2 ]; then
	echo "usage: $0 CLIENT START_EXPOSURE_US" >&2
	exit 2
fi
client=$1
start=$2

skip() {
	echo "SKIP: $*"
	exit 77
}

for tool in arv-fake-gv-camera-0.8 unshare ip timeout; do
	command -v "$tool" >/dev/null 2>&1 || skip "$tool not installed (arv-fake-gv-camera-0.8: package aravis-tools; unshare: util-linux; ip: iproute2)"
done
[ -x "$client" ] || { echo "client $client not built" >&2; exit 1; }

# A network namespace of our own: as root directly, else inside a user
# namespace where we are root.
if unshare -n true 2>/dev/null; then
	set -- unshare -n
elif unshare -r -n true 2>/dev/null; then
	set -- unshare -r -n
else
	skip "cannot create a private network namespace (unshare -n not permitted)"
fi

camera_log=$(mktemp "${TMPDIR:-/tmp}/ae-fake-gv-camera.XXXXXX") || exit 1

# Inside the namespace: bring lo up, start the camera on 127.0.0.1, run the
# client with a time limit, and always end the camera by its PID.
"$@" sh -c '
	client=$1 start=$2 camera_log=$3
	ip link set lo up || { echo "SKIP: cannot bring lo up in the namespace"; exit 77; }
	arv-fake-gv-camera-0.8 -i 127.0.0.1 >"$camera_log" 2>&1 &
	cam=$!
	stop_camera() {
		kill "$cam" 2>/dev/null
		wait "$cam" 2>/dev/null
	}
	trap "stop_camera" EXIT
	trap "stop_camera; trap - EXIT; exit 143" TERM INT
	timeout -k 5 90 "$client" 127.0.0.1 "$start"
	rc=$?
	stop_camera
	trap - EXIT
	if kill -0 "$cam" 2>/dev/null; then
		echo "FAIL: fake camera (pid $cam) still running" >&2
		kill -9 "$cam" 2>/dev/null
		rc=1
	fi
	[ "$rc" = 124 ] && echo "FAIL: client timed out"
	exit $rc
' sh "$client" "$start" "$camera_log"
rc=$?

if [ "$rc" != 0 ] && [ "$rc" != 77 ] && [ -s "$camera_log" ]; then
	echo "--- arv-fake-gv-camera-0.8 output ---"
	cat "$camera_log"
fi
rm -f "$camera_log"
exit $rc
