/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/controller.h"

#include <algorithm>
#include <cmath>

namespace autoexposure {

const char *controller_state_name(ControllerState state)
{
	switch (state) {
	case ControllerState::Searching:
		return "searching";
	case ControllerState::Converged:
		return "converged";
	case ControllerState::Locked:
		return "locked";
	case ControllerState::Probing:
		return "probing";
	}
	return "searching";
}

ImageView metric_region(const FrameContext &frame, double enlarge, int min_pixels)
{
	if (!frame.image)
		return ImageView();
	if (!frame.targets || frame.targets->empty())
		return *frame.image;
	double x0 = 1.0, y0 = 1.0, x1 = 0.0, y1 = 0.0;
	for (const TargetQuad &t : *frame.targets) {
		const NormalizedRect b = t.bounds();
		x0 = std::min(x0, b.x);
		y0 = std::min(y0, b.y);
		x1 = std::max(x1, b.x + b.width);
		y1 = std::max(y1, b.y + b.height);
	}
	if (!(x1 > x0 && y1 > y0))
		return *frame.image;
	const double w = frame.image->width, h = frame.image->height;
	const double cx = (x0 + x1) / 2.0 * w, cy = (y0 + y1) / 2.0 * h;
	const double half_w = std::max((x1 - x0) * w * enlarge, double(min_pixels)) / 2.0;
	const double half_h = std::max((y1 - y0) * h * enlarge, double(min_pixels)) / 2.0;
	/* A detector's box need only overlap the frame: it may reach 1e300 px
	 * past it, its span even overflow to inf. Clipped to the frame before
	 * the int conversion (crop() would clip there anyway); NaN gives 0. */
	auto clip = [](double v, double size) { return v > 0.0 ? std::min(v, size) : 0.0; };
	const int px = static_cast<int>(std::floor(clip(cx - half_w, w)));
	const int py = static_cast<int>(std::floor(clip(cy - half_h, h)));
	const int px1 = static_cast<int>(std::ceil(clip(cx + half_w, w)));
	const int py1 = static_cast<int>(std::ceil(clip(cy + half_h, h)));
	const ImageView region = frame.image->crop(px, py, px1 - px, py1 - py);
	return region.valid() ? region : *frame.image;
}

} /* namespace autoexposure */
