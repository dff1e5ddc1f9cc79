/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * gst_ae_detections_event_parse() on whatever a GstStructure string can
 * hold: any field types, nesting and counts. The input is the string; a
 * parsed event must be valid, parse back equal after a round trip, and a
 * rejected one must leave nothing allocated and say why.
 */
#include <gst/gst.h>

#include <string>

#include "fuzz_input.h"
#include "gst_fuzz.h"
#include "detections_compare.h"

extern "C" int LLVMFuzzerInitialize(int *argc, char ***argv)
{
	gst_fuzz_init(argc, argv);
	return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
	const std::string text(reinterpret_cast<const char *>(data), size);
	GstStructure *s = gst_structure_from_string(text.c_str(), nullptr);
	if (s == nullptr)
		return 0;
	GstStructure *copy = gst_structure_copy(s);
	GstEvent *event = gst_event_new_custom(GST_EVENT_CUSTOM_UPSTREAM, s);

	GstAeDetections d;
	gchar *error = nullptr;
	const gboolean ok = gst_ae_detections_event_parse(event, &d, &error);
	FUZZ_CHECK(ok == (error == nullptr));
	if (ok) {
		FUZZ_CHECK(gst_ae_event_is_detections(event));
		FUZZ_CHECK(gst_ae_detections_is_valid(&d, nullptr));
		check_round_trip(d);
	} else {
		FUZZ_CHECK(d.n_boxes == 0 && d.boxes == nullptr);
	}
	gst_ae_detections_clear(&d);
	g_free(error);
	gst_event_unref(event);

	/* The same structure travelling downstream is not a detections event. */
	GstEvent *downstream = gst_event_new_custom(GST_EVENT_CUSTOM_DOWNSTREAM, copy);
	FUZZ_CHECK(!gst_ae_event_is_detections(downstream));
	FUZZ_CHECK(!gst_ae_detections_event_parse(downstream, &d, nullptr));
	gst_event_unref(downstream);
	return 0;
}
