/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/cycle_detector.h"

#include <cmath>

namespace autoexposure {

namespace {

const double kMinSwing = std::log(1.5);
constexpr double kRepeat = 0.25; /* back within this share of a swing */

} /* namespace */

void CycleDetector::reset()
{
	*this = CycleDetector();
}

bool CycleDetector::observe(const FrameBrightness &b)
{
	/* Black and clipped frames count at their floor and ceiling: a cycle
	 * from limit to limit is the one that matters most. */
	log_[2] = log_[1];
	log_[1] = log_[0];
	log_[0] = b.log_mean;
	if (have_ < 3)
		have_++;
	if (have_ < 3) {
		swings_ = 0;
		return false;
	}
	const double swing = log_[0] - log_[1];
	const double before = log_[1] - log_[2];
	const bool swings = std::fabs(swing) >= kMinSwing && std::fabs(before) >= kMinSwing &&
			    swing * before < 0.0 &&
			    std::fabs(log_[0] - log_[2]) <= kRepeat * std::fabs(swing);
	swings_ = swings ? swings_ + 1 : 0;
	return swings_ >= kSwings;
}

} /* namespace autoexposure */
