/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * What the GStreamer targets share: gst_init() without a registry and the
 * leak suppressions (defined here: include in one file per target).
 */
#pragma once

#include <gst/gst.h>

/* For LLVMFuzzerInitialize(). No elements are needed: no registry, no plugin scan. */
inline void gst_fuzz_init(int *argc, char ***argv)
{
	g_setenv("GST_REGISTRY_DISABLE", "yes", TRUE);
	gst_init(argc, argv);
}

/*
 * Two leaks that are not this project's, left out of LeakSanitizer's check
 * (when the target is built with it). GLib's and GStreamer's frames have no
 * frame pointers, so malloc stacks are unwound the slow way to name them.
 *  - GStreamer 1.22's gst_structure_from_string() leaks the list value it
 *    started on some malformed strings (208 bytes for "a, b={1,="): the
 *    harness turning the fuzzer's text into a structure.
 *  - GLib drops its quark table, allocated in its library constructor
 *    (_dl_init), each time 2048 new quarks (field names) outgrow it: on
 *    purpose, so lookups need no lock (gquark.c: "This leaks the old quarks
 *    array").
 */
extern "C" const char *__asan_default_options();
extern "C" const char *__asan_default_options()
{
	return "fast_unwind_on_malloc=0";
}

extern "C" const char *__lsan_default_suppressions();
extern "C" const char *__lsan_default_suppressions()
{
	return "leak:gst_structure_from_string\n"
	       "leak:_dl_init\n";
}
