/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/scene_lines.h"

#include <algorithm>

namespace autoexposure::sim {

namespace {

/* The parameter interval [*t0, *t1] of s inside the rectangle; false when empty. */
bool inside_interval(const LineSegment &s, double x0, double y0, double x1, double y1,
		     double *t0, double *t1)
{
	const double dx = s.x1_px - s.x0_px, dy = s.y1_px - s.y0_px;
	const double p[4] = { -dx, dx, -dy, dy };
	const double q[4] = { s.x0_px - x0, x1 - s.x0_px, s.y0_px - y0, y1 - s.y0_px };
	double a = 0.0, b = 1.0;
	for (int i = 0; i < 4; i++) {
		if (p[i] == 0.0) {
			if (q[i] < 0.0)
				return false;
			continue;
		}
		const double t = q[i] / p[i];
		if (p[i] < 0.0)
			a = std::max(a, t);
		else
			b = std::min(b, t);
	}
	*t0 = a;
	*t1 = b;
	return a < b;
}

LineSegment piece(const LineSegment &s, double t0, double t1)
{
	const double dx = s.x1_px - s.x0_px, dy = s.y1_px - s.y0_px;
	return { s.x0_px + t0 * dx, s.y0_px + t0 * dy, s.x0_px + t1 * dx, s.y0_px + t1 * dy };
}

} /* namespace */

bool clip_segment(const LineSegment &s, double x0, double y0, double x1, double y1,
		  LineSegment *out)
{
	double t0, t1;
	if (!inside_interval(s, x0, y0, x1, y1, &t0, &t1))
		return false;
	*out = piece(s, t0, t1);
	return true;
}

void subtract_rect(const LineSegment &s, double x0, double y0, double x1, double y1,
		   LineSegments *out)
{
	double t0, t1;
	if (!inside_interval(s, x0, y0, x1, y1, &t0, &t1)) {
		out->push_back(s);
		return;
	}
	if (t0 > 0.0)
		out->push_back(piece(s, 0.0, t0));
	if (t1 < 1.0)
		out->push_back(piece(s, t1, 1.0));
}

} /* namespace autoexposure::sim */
