/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <vector>

#include "autoexposure/exposure_settings.h"

namespace autoexposure {

/**
 * Knows which settings a frame was taken with when the camera does not say:
 * a request issued after frame n is in effect from frame n + control_delay.
 * A ring of the last requests, like libcamera's DelayedControls.
 */
class DelayedSettings
{
public:
	explicit DelayedSettings(unsigned control_delay_frames = 2);

	/** Forgets all requests; frames before any request were taken with @p initial. */
	void reset(const ExposureSettings &initial);
	void set_control_delay(unsigned frames);
	unsigned control_delay() const { return delay_; }

	/** Records a request issued after processing @p frame (frames count up). */
	void push(std::uint64_t frame, const ExposureSettings &request);

	/** Settings in effect for @p frame according to the request history. */
	ExposureSettings in_effect(std::uint64_t frame) const;

	/** What @p frame was taken with: the frame's own metadata wins when it has any. */
	ExposureSettings paired(std::uint64_t frame, const ExposureSettings *from_metadata) const
	{
		return from_metadata ? *from_metadata : in_effect(frame);
	}

private:
	struct Entry {
		std::uint64_t frame;
		ExposureSettings settings;
	};

	unsigned delay_;
	ExposureSettings initial_; /**< in effect before the oldest request kept */
	std::vector<Entry> ring_; /**< capacity delay_ + 2, oldest overwritten */
	std::size_t next_ = 0;
	std::size_t count_ = 0;
};

} /* namespace autoexposure */
