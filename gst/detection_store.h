/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <gst/gst.h>

#include <mutex>
#include <string>

#include "autoexposure/target_quad.h"
#include "gst/autoexposure/detection-event.h"

/*
 * The targets a downstream detector reported, shared between the thread
 * that delivers its upstream events and the streaming thread that meters.
 * Boxes are kept in fractions of the detector's frame, so they hold when
 * the detector sees a scaled copy of the stream.
 */
class DetectionStore
{
public:
	/*
	 * Replaces the stored targets with @detections (an event with no boxes
	 * means the detector looked and found nothing). They age from the
	 * event's running time, or from the last frame's when it has none.
	 */
	void update(const GstAeDetections &detections);

	/* The targets reported for a frame no older than @timeout before @now
	 * (the running time of the frame being metered); older ones are dropped. */
	autoexposure::TargetList fresh(GstClockTime now, GstClockTime timeout);

	void clear();

	/* Counts one malformed event; TRUE the first time (warn once per stream). */
	bool note_malformed();

private:
	std::mutex lock_;
	autoexposure::TargetList targets_;
	GstClockTime time_ = GST_CLOCK_TIME_NONE;
	GstClockTime last_frame_time_ = GST_CLOCK_TIME_NONE;
	guint malformed_ = 0;
};

/* Targets from the GstVideoRegionOfInterestMetas on @buffer of a
 * @width × @height frame (a detector placed upstream). */
autoexposure::TargetList targets_from_roi_metas(GstBuffer *buffer, guint width, guint height);
