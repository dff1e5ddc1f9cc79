/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <vector>

namespace autoexposure::sim {

/**
 * A straight edge of a simulated view, end points in pixels with pixel
 * centres at integers (OpenCV's convention, as cv::HoughLines sees it): the
 * boundary between columns 99 and 100 lies at x = 99.5.
 */
struct LineSegment {
	double x0_px, y0_px, x1_px, y1_px;
};

using LineSegments = std::vector<LineSegment>;

/**
 * Clips @p s to the rectangle [x0, x1] × [y0, y1]; false when nothing of it
 * is inside (Liang–Barsky).
 */
bool clip_segment(const LineSegment &s, double x0, double y0, double x1, double y1,
		  LineSegment *out);

/**
 * The parts of @p s outside the rectangle [x0, x1] × [y0, y1] (an occluder),
 * appended to @p out: none, one or two pieces.
 */
void subtract_rect(const LineSegment &s, double x0, double y0, double x1, double y1,
		   LineSegments *out);

} /* namespace autoexposure::sim */
