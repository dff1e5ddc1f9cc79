#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# `meson install` honours --prefix: a lean build of the source tree (no
# tools, examples or tests) configured with --prefix=TMP/prefix, DESTDIR
# unset, plans every file under the prefix (checked before anything is
# written, so a wrong rule cannot touch the system), installs there, and
# gst-inspect-1.0 loads the plugin from the prefix alone: GST_PLUGIN_PATH,
# no system plugins, a fresh registry, no LD_LIBRARY_PATH, so the helper
# library libgstautoexposure-1.0.so.0 is found through the plugin's RUNPATH.
#
#   prefix_install.sh SOURCE_DIR
#
# AE_BUILD_JOBS (default 2) sets the build's jobs.
set -uo pipefail
src=${1:?usage: prefix_install.sh SOURCE_DIR}
unset DESTDIR LD_LIBRARY_PATH GST_PLUGIN_PATH_1_0
tmp=$(mktemp -d "${TMPDIR:-/tmp}/ae-install.XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix
fail() { echo "prefix_install: $*" >&2; exit 1; }

start=$(date +%s)
# plain: no optimisation, the quickest build that installs the same files.
meson setup "$tmp/build" "$src" --prefix="$prefix" --buildtype=plain \
  -Dtools=false -Dexamples=false -Dtests=false -Daravis=disabled -Dapriltag=disabled \
  >"$tmp/setup.log" 2>&1 || { cat "$tmp/setup.log"; fail "meson setup failed"; }

plan=$(meson introspect "$tmp/build" --installed) || fail "meson introspect failed"
outside=$(python3 -c '
import json, sys
prefix = sys.argv[1] + "/"
for dest in json.load(sys.stdin).values():
    if not dest.startswith(prefix):
        print(dest)' "$prefix" <<<"$plan")
[ -z "$outside" ] || fail "would install outside the prefix:"$'\n'"$outside"

libdir=$(meson introspect "$tmp/build" --buildoptions | python3 -c '
import json, sys
print(next(o["value"] for o in json.load(sys.stdin) if o["name"] == "libdir"))')
plugins=$prefix/$libdir/gstreamer-1.0
grep -q "\"$plugins/libgstautoexposure.so\"" <<<"$plan" \
  || fail "the plugin is not planned for $plugins"

ninja -C "$tmp/build" -j "${AE_BUILD_JOBS:-2}" >"$tmp/build.log" 2>&1 \
  || { tail -40 "$tmp/build.log"; fail "build failed"; }
built=$(date +%s)
meson install -C "$tmp/build" --no-rebuild >"$tmp/install.log" 2>&1 \
  || { cat "$tmp/install.log"; fail "meson install failed"; }
[ -f "$plugins/libgstautoexposure.so" ] || fail "no $plugins/libgstautoexposure.so"
[ -f "$prefix/$libdir/libgstautoexposure-1.0.so.0" ] || fail "no helper library in $libdir"

export GST_PLUGIN_PATH=$plugins GST_PLUGIN_SYSTEM_PATH_1_0="" GST_PLUGIN_SYSTEM_PATH=""
export GST_REGISTRY_1_0=$tmp/registry.bin GST_REGISTRY_FORK=yes
for element in autoexposure hdrsimsrc; do
  out=$(gst-inspect-1.0 "$element" 2>&1) || { echo "$out"; fail "gst-inspect-1.0 $element failed"; }
  grep -q "Filename  *$plugins/libgstautoexposure.so" <<<"$out" \
    || { echo "$out"; fail "$element not loaded from $plugins"; }
done
blacklisted=$(gst-inspect-1.0 -b 2>&1)
grep -q "libgstautoexposure" <<<"$blacklisted" && { echo "$blacklisted"; fail "blacklisted"; }
echo "prefix_install: configure and build $((built - start)) s, install and load" \
  "$(( $(date +%s) - built )) s"
