/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "detection_store.h"

#include <gst/video/video.h>

namespace ae = autoexposure;

void DetectionStore::update(const GstAeDetections &detections)
{
	ae::TargetList targets;
	targets.reserve(detections.n_boxes);
	const double w = detections.frame_width;
	const double h = detections.frame_height;
	for (guint i = 0; i < detections.n_boxes; i++) {
		const GstAeDetectionBox &box = detections.boxes[i];
		ae::TargetQuad q;
		for (int c = 0; c < 4; c++) {
			q.corners[2 * c] = box.corners[2 * c] / w;
			q.corners[2 * c + 1] = box.corners[2 * c + 1] / h;
		}
		q.confidence = box.confidence;
		q.id = box.id;
		targets.push_back(q);
	}
	std::lock_guard<std::mutex> guard(lock_);
	targets_.swap(targets);
	time_ = GST_CLOCK_TIME_IS_VALID(detections.running_time) ? detections.running_time
								 : last_frame_time_;
}

ae::TargetList DetectionStore::fresh(GstClockTime now, GstClockTime timeout)
{
	std::lock_guard<std::mutex> guard(lock_);
	last_frame_time_ = now;
	if (targets_.empty())
		return {};
	/* Without times on either side there is nothing to age by: keep them. */
	if (GST_CLOCK_TIME_IS_VALID(now) && GST_CLOCK_TIME_IS_VALID(time_) && now > time_ &&
	    now - time_ > timeout) {
		targets_.clear();
		return {};
	}
	return targets_;
}

void DetectionStore::clear()
{
	std::lock_guard<std::mutex> guard(lock_);
	targets_.clear();
	time_ = GST_CLOCK_TIME_NONE;
	last_frame_time_ = GST_CLOCK_TIME_NONE;
	malformed_ = 0;
}

bool DetectionStore::note_malformed()
{
	std::lock_guard<std::mutex> guard(lock_);
	return malformed_++ == 0;
}

ae::TargetList targets_from_roi_metas(GstBuffer *buffer, guint width, guint height)
{
	ae::TargetList targets;
	if (width == 0 || height == 0)
		return targets;
	gpointer state = nullptr;
	GstMeta *meta;
	while ((meta = gst_buffer_iterate_meta_filtered(buffer, &state,
							  GST_VIDEO_REGION_OF_INTEREST_META_API_TYPE))) {
		const auto *roi = reinterpret_cast<GstVideoRegionOfInterestMeta *>(meta);
		if (roi->w == 0 || roi->h == 0 || roi->x >= width || roi->y >= height)
			continue;
		const double x0 = static_cast<double>(roi->x) / width;
		const double y0 = static_cast<double>(roi->y) / height;
		const double x1 = static_cast<double>(roi->x + roi->w) / width;
		const double y1 = static_cast<double>(roi->y + roi->h) / height;
		ae::TargetQuad q;
		const double c[8] = {x0, y0, x1, y0, x1, y1, x0, y1};
		for (int i = 0; i < 8; i++)
			q.corners[i] = c[i];
		q.id = roi->id;
		targets.push_back(q);
		if (targets.size() >= GST_AE_DETECTIONS_MAX_BOXES)
			break;
	}
	return targets;
}
