/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <vector>

#include "autoexposure/metering.h"

namespace autoexposure {

/**
 * A detected target: a quadrilateral in fractions of the frame ((0,0) top
 * left, (1,1) bottom right), so it holds at any resolution the detector and
 * the controller see.
 */
struct TargetQuad {
	double corners[8] = {}; /**< x1 y1 … x4 y4, fractions of width / height */
	double confidence = 1.0;
	int id = -1;

	/** Axis-aligned bounds of the corners, in fractions of the frame. */
	NormalizedRect bounds() const;
};

using TargetList = std::vector<TargetQuad>;

} /* namespace autoexposure */
