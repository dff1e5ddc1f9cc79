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
 *   pan[,speed=PX_PER_FRAME][,width=W][,every=K][,deg=D]
 *       the window moves speed (default 2) output pixels per frame, back
 *       and forth across a scene W (default 1.5, 1..8) times as wide as the
 *       frame. With every=K it moves in jumps, K·speed pixels every K frames
 *       (pan actions, as the paper's ≈ 10° pans); deg=D (with every, instead
 *       of speed) makes each jump a turn of D degrees, f · tan D pixels with
 *       f = kFocalLengthFrameHeights frame heights.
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
	/**
	 * Left edge of the crop window at @p frame, in 0..range_px (bouncing),
	 * for a frame @p frame_height_px high (needed by deg=).
	 */
	int crop_x(std::uint64_t frame, int range_px, int frame_height_px = 0) const;

	bool operator==(const MotionPath &o) const
	{
		return speed_px_ == o.speed_px_ && overscan_ == o.overscan_ &&
		       every_ == o.every_ && step_deg_ == o.step_deg_;
	}
	bool operator!=(const MotionPath &o) const { return !(*this == o); }

private:
	double speed_px_ = 0.0;
	double overscan_ = 1.0;
	double every_ = 0.0;    /**< frames between jumps; 0: continuous */
	double step_deg_ = 0.0; /**< > 0: each jump turns this many degrees */
};

} /* namespace autoexposure::sim */
