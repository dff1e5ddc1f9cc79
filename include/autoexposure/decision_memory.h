/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>

#include "autoexposure/controller.h"
#include "autoexposure/exposure_allocator.h"

namespace autoexposure {

/**
 * Fills @p out's request with the allocator's split of @p wanted_ev_us for a
 * frame taken with @p taken_with, and marks a searching controller Locked
 * when a limit keeps the request where the frame already was.
 */
void request_exposure_value(const ExposureAllocator &allocator,
			    const ExposureSettings &taken_with, double wanted_ev_us,
			    ControllerOutput *out);

/**
 * The last decision that moved the exposure. Frames taken with the setting
 * it was made from are still in flight (control delay) and repeat it, so
 * that noise cannot split the frames of one delay into chains that each
 * settle somewhere else.
 */
class DecisionMemory
{
public:
	void reset() { ev_us_ = 0.0; }

	/** The decision a frame taken at @p ev_us must repeat, or nullptr. */
	const ControllerOutput *repeat(double ev_us, std::uint64_t frame) const;

	/** Remembers @p out, made from frame @p frame taken at @p ev_us, if it moved the exposure. */
	void record(const ControllerOutput &out, double ev_us, std::uint64_t frame);

private:
	double ev_us_ = 0.0; /**< 0: nothing to repeat */
	std::uint64_t frame_ = 0;
	ControllerOutput decision_;
};

} /* namespace autoexposure */
