/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/decision_memory.h"

#include <cmath>

namespace autoexposure {

namespace {

/* Exposure values closer than this (in ln) are the same setting. */
constexpr double kSameSettings = 1e-3;

} /* namespace */

void request_exposure_value(const ExposureAllocator &allocator,
			    const ExposureSettings &taken_with, double wanted_ev_us,
			    ControllerOutput *out)
{
	out->request = allocator.split(wanted_ev_us, taken_with.focus);
	out->has_request = true;

	const double ev_us = exposure_value_us(taken_with);
	const double got_ev_us = exposure_value_us(out->request);
	if (out->state == ControllerState::Searching &&
	    std::fabs(std::log(got_ev_us / wanted_ev_us)) > 1e-3 &&
	    std::fabs(std::log(got_ev_us / ev_us)) < 1e-3)
		out->state = ControllerState::Locked; /* pinned at a limit */
}

const ControllerOutput *DecisionMemory::repeat(double ev_us, std::uint64_t frame) const
{
	if (ev_us_ > 0.0 && std::fabs(std::log(ev_us / ev_us_)) < kSameSettings &&
	    frame >= frame_ && frame - frame_ <= kMaxInFlightFrames)
		return &decision_;
	return nullptr;
}

void DecisionMemory::record(const ControllerOutput &out, double ev_us, std::uint64_t frame)
{
	const bool moved = std::fabs(std::log(exposure_value_us(out.request) / ev_us)) >= kSameSettings;
	ev_us_ = moved ? ev_us : 0.0;
	if (moved) {
		decision_ = out;
		frame_ = frame;
	}
}

} /* namespace autoexposure */
