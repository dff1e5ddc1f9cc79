/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include "gst/autoexposure/detection-event.h"

#include "fuzz_input.h"

/* Field by field: a parsed event must give back exactly what was sent. */
inline bool
same_detections(const GstAeDetections &a, const GstAeDetections &b)
{
	if (a.pts != b.pts || a.running_time != b.running_time ||
	    a.frame_width != b.frame_width || a.frame_height != b.frame_height ||
	    a.n_boxes != b.n_boxes)
		return false;
	for (guint i = 0; i < a.n_boxes; i++) {
		const GstAeDetectionBox &x = a.boxes[i], &y = b.boxes[i];
		if (x.confidence != y.confidence || x.id != y.id)
			return false;
		for (int c = 0; c < 8; c++)
			if (x.corners[c] != y.corners[c])
				return false;
	}
	return true;
}

/* A parsed (hence valid) set sent again through a new event parses back equal. */
inline void
check_round_trip(const GstAeDetections &d)
{
	GstEvent *event = gst_ae_detections_event_new(&d);
	FUZZ_CHECK(event != nullptr);
	GstAeDetections back;
	gchar *error = nullptr;
	FUZZ_CHECK(gst_ae_detections_event_parse(event, &back, &error));
	FUZZ_CHECK(error == nullptr);
	FUZZ_CHECK(same_detections(d, back));
	gst_ae_detections_clear(&back);
	gst_event_unref(event);
}
