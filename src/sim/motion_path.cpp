/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/motion_path.h"

#include <algorithm>
#include <cmath>

#include "autoexposure/sim/defocus_blur.h"

#include "autoexposure/sim/spec_parser.h"

namespace autoexposure::sim {

bool MotionPath::parse(const std::string &text, MotionPath *path, std::string *error)
{
	MotionPath parsed;
	auto read_pan = [&parsed](const SpecTerm &spec, SpecFieldReader &r, std::string *err) {
		parsed.speed_px_ = 2.0;
		parsed.overscan_ = 1.5;
		if (!r.number("speed", &parsed.speed_px_, 0.0, 1e4, false, err) ||
		    !r.number("width", &parsed.overscan_, 1.0, 8.0, false, err) ||
		    !r.number("every", &parsed.every_, 1.0, 1e6, false, err) ||
		    !r.number("deg", &parsed.step_deg_, 0.0, 80.0, false, err))
			return false;
		if (parsed.every_ != std::floor(parsed.every_)) {
			*err = "pan every= must be a whole number of frames";
			return false;
		}
		const bool has_speed = std::any_of(spec.fields.begin(), spec.fields.end(),
						   [](const auto &f) { return f.first == "speed"; });
		if (parsed.step_deg_ > 0.0 && (parsed.every_ == 0.0 || has_speed)) {
			*err = "pan deg= needs every= and replaces speed=";
			return false;
		}
		return true;
	};
	if (!parse_none_or_term(text, "motion", "pan", "none or pan,speed=…", read_pan, error))
		return false;
	*path = parsed;
	return true;
}

int MotionPath::crop_x(std::uint64_t frame, int range_px, int frame_height_px) const
{
	double speed = speed_px_;
	if (step_deg_ > 0.0)
		speed = kFocalLengthFrameHeights * frame_height_px *
			std::tan(step_deg_ * 3.14159265358979323846 / 180.0) / every_;
	if (range_px <= 0 || speed <= 0.0)
		return 0;
	double travelled = static_cast<double>(frame);
	if (every_ > 0.0)
		travelled = std::floor(travelled / every_) * every_;
	/* A triangle wave: out to range_px, back to 0, and again. */
	const double period = 2.0 * range_px;
	double pos = std::fmod(speed * travelled, period);
	if (pos > range_px)
		pos = period - pos;
	return static_cast<int>(std::lround(pos));
}

} /* namespace autoexposure::sim */
