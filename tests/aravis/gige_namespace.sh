#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
#
# Runs a client against the GigE Vision fake camera over loopback inside a
# private network namespace: nothing outside the namespace ever sees a GVCP
# packet, and the namespace has no interface but lo, so even an Aravis
# discovery broadcast could not leave it.
#
#   gige_namespace.sh TIMEOUT_S CLIENT ARG        CLIENT 127.0.0.1 ARG
#   gige_namespace.sh TIMEOUT_S CLIENT --camera-pid
#                                                 CLIENT 127.0.0.1 CAMERA_PID
#   gige_namespace.sh TIMEOUT_S CLIENT --two-cameras
#                                                 CLIENT 127.0.0.1 127.0.0.2
#
# The client gets TIMEOUT_S seconds. ae_gige_client (closed loop, ARG the
# start exposure in µs) and ae_gige_fault_client (kills the camera by the
# PID it is given, mid-stream) use it. A client that times out or dies of a
# signal fails; the camera is always ended by its PID. --two-cameras adds
# 127.0.0.2 to lo and a second fake camera on it (ae_gige_rig_client, a rig). Exit 77 (meson:
# skipped) when the tools are not installed or network namespaces are not
# permitted here.
set -u

if [ $# -ne 3 ]; then
	echo "usage: $0 TIMEOUT_S CLIENT ARG|--camera-pid" >&2
	exit 2
fi
limit=$1 client=$2 arg=$3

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

"$@" sh -c '
	limit=$1 client=$2 arg=$3 camera_log=$4
	ip link set lo up || { echo "SKIP: cannot bring lo up in the namespace"; exit 77; }
	arv-fake-gv-camera-0.8 -i 127.0.0.1 >"$camera_log" 2>&1 &
	cam=$!
	cam2=
	if [ "$arg" = --two-cameras ]; then
		ip addr add 127.0.0.2/8 dev lo || { echo "SKIP: cannot add 127.0.0.2 to lo"; kill "$cam"; exit 77; }
		arv-fake-gv-camera-0.8 -i 127.0.0.2 >>"$camera_log" 2>&1 &
		cam2=$!
		arg=127.0.0.2
	fi
	stop_camera() {
		kill "$cam" $cam2 2>/dev/null
		wait "$cam" $cam2 2>/dev/null
	}
	trap "stop_camera" EXIT
	trap "stop_camera; trap - EXIT; exit 143" TERM INT
	[ "$arg" = --camera-pid ] && arg=$cam
	timeout -k 5 "$limit" "$client" 127.0.0.1 "$arg"
	rc=$?
	stop_camera
	trap - EXIT
	for pid in "$cam" $cam2; do
		if kill -0 "$pid" 2>/dev/null; then
			echo "FAIL: fake camera (pid $pid) still running" >&2
			kill -9 "$pid" 2>/dev/null
			rc=1
		fi
	done
	case $rc in
	124|137) echo "FAIL: client hung (timed out after $limit s)"; rc=1 ;;
	0|1|2|77) ;;
	*) echo "FAIL: client crashed (exit $rc)"; rc=1 ;;
	esac
	exit $rc
' sh "$limit" "$client" "$arg" "$camera_log"
rc=$?

if [ "$rc" != 0 ] && [ "$rc" != 77 ] && [ -s "$camera_log" ]; then
	echo "--- arv-fake-gv-camera-0.8 output ---"
	cat "$camera_log"
fi
rm -f "$camera_log"
exit $rc
