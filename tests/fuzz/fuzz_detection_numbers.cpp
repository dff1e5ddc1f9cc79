/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * gst_ae_detections_is_valid() and gst_ae_detections_event_new() on raw
 * numbers: any frame size, box count (past GST_AE_DETECTIONS_MAX_BOXES
 * too), NaN, infinite and huge corners and confidences. An event is made
 * exactly when the set is valid, and it parses back to the same numbers.
 */
#include <gst/gst.h>

#include <vector>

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
	FuzzInput in(data, size);
	GstAeDetections d{};
	d.pts = in.boolean() ? GST_CLOCK_TIME_NONE : in.take<std::uint64_t>();
	d.running_time = in.boolean() ? GST_CLOCK_TIME_NONE : in.take<std::uint64_t>();
	/* Mostly sizes a camera has, sometimes 0 or anything. */
	d.frame_width = in.boolean() ? in.take<std::uint32_t>() : in.range(1, 4096);
	d.frame_height = in.boolean() ? in.take<std::uint32_t>() : in.range(1, 4096);
	const guint n = in.range(0, GST_AE_DETECTIONS_MAX_BOXES + 4);
	const bool null_boxes = in.range(0, 15) == 0;

	std::vector<GstAeDetectionBox> boxes(n);
	for (GstAeDetectionBox &box : boxes) {
		/* A corner is either a raw number or a small offset of the one before,
		 * so valid boxes (positive area, inside the frame) are common. */
		for (int c = 0; c < 8; c++)
			box.corners[c] = in.boolean() || c < 2 ? in.number()
							       : box.corners[c - 2] + in.range(0, 64);
		box.confidence = in.boolean() ? in.number() : in.range(0, 100) / 100.0;
		box.id = in.take<std::int32_t>();
	}
	d.n_boxes = n;
	d.boxes = null_boxes ? nullptr : boxes.data();

	gchar *error = nullptr;
	const gboolean valid = gst_ae_detections_is_valid(&d, &error);
	FUZZ_CHECK(valid == (error == nullptr));
	g_free(error);

	GstEvent *event = gst_ae_detections_event_new(&d);
	FUZZ_CHECK((event != nullptr) == static_cast<bool>(valid));
	if (event) {
		GstAeDetections back;
		FUZZ_CHECK(gst_ae_detections_event_parse(event, &back, nullptr));
		FUZZ_CHECK(same_detections(d, back));
		gst_ae_detections_clear(&back);
		gst_event_unref(event);
	}
	return 0;
}
