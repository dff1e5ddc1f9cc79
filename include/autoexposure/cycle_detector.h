/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include "autoexposure/delay_estimator.h"

namespace autoexposure {

/**
 * Notices a limit cycle: the brightness jumping back and forth between two
 * levels, frame after frame (each swing at least 1.5× and back to within a
 * quarter of a swing of where it was two frames before). A search that
 * sweeps outwards does not repeat itself, so it is not one.
 */
class CycleDetector
{
public:
	static constexpr int kSwings = 8; /**< swings in a row that make a cycle */

	void reset();
	/** Adds frame's brightness; true when the last kSwings frames cycle. */
	bool observe(const FrameBrightness &b);

private:
	double log_[3] = {0.0, 0.0, 0.0}; /* newest first */
	int have_ = 0;
	int swings_ = 0;
};

} /* namespace autoexposure */
