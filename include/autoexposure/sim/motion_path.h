/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <string>

namespace autoexposure::sim {

/**
 * Camera motion over a scene wider than the frame: the frame is a crop
 * window of the scene.
 *
 * Syntax (GstStructure-like, like IlluminationScript):
 *   none
 *   pan[,speed=PX_PER_FRAME][,width=W]   the window moves speed (default 2)
 *                                        output pixels per frame, back and
 *                                        forth across a scene W (default 1.5,
 *                                        1..8) times as wide as the frame
 */
class MotionPath
{
public:
	/** No motion. */
	MotionPath() = default;

	/** Parses @p text; on failure *path is untouched and *error says why. */
	static bool parse(const std::string &text, MotionPath *path,
			  std::string *error);

	/** Scene width over frame width: how much wider the scene is rendered. */
	double overscan() const { return overscan_; }
	/** Left edge of the crop window at @p frame, in 0..range_px (bouncing). */
	int crop_x(std::uint64_t frame, int range_px) const;

	bool operator==(const MotionPath &o) const
	{
		return speed_px_ == o.speed_px_ && overscan_ == o.overscan_;
	}
	bool operator!=(const MotionPath &o) const { return !(*this == o); }

private:
	double speed_px_ = 0.0;
	double overscan_ = 1.0;
};

} /* namespace autoexposure::sim */
