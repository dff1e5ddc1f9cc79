/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/target_script.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "autoexposure/sim/spec_parser.h"

namespace autoexposure::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMaxFrame = 1e9;

} /* namespace */

bool TargetScript::parse(const std::string &text, TargetScript *script, std::string *error)
{
	TargetScript t;
	auto read_tag = [&t](const SpecTerm &, SpecFieldReader &r, std::string *err) {
		t.active_ = true;
		double id = 0.0;
		const bool ok =
			r.word("family", &t.family_,
			       {"tag36h11", "tag25h9", "tag16h5", "tagStandard41h12"}, err) &&
			r.number("id", &id, 0.0, 1e6, false, err) &&
			r.number("x", &t.x_, 0.0, 1.0, false, err) &&
			r.number("y", &t.y_, 0.0, 1.0, false, err) &&
			r.number("size", &t.size_, 1e-3, 4.0, false, err) &&
			r.number("from", &t.from_, 1e-3, 4.0, false, err) &&
			r.number("start", &t.start_, 0.0, kMaxFrame, false, err) &&
			r.number("frames", &t.frames_, 1.0, kMaxFrame, false, err) &&
			r.number("angle", &t.angle_deg_, -360.0, 360.0, false, err) &&
			r.number("irradiance", &t.irradiance_, 0.0, 1e6, false, err) &&
			r.number("black", &t.black_, 0.0, 1.0, false, err) &&
			r.number("white", &t.white_, 0.0, 1.0, false, err);
		if (!ok)
			return false;
		if (id != std::floor(id)) {
			*err = "target id must be a whole number";
			return false;
		}
		t.id_ = static_cast<int>(id);
		if (!(t.white_ > t.black_)) {
			*err = "target white reflectance must exceed black";
			return false;
		}
		return true;
	};
	if (!parse_none_or_term(text, "target", "tag", "none or tag,…", read_tag, error))
		return false;
	*script = t;
	return true;
}

TargetPose TargetScript::pose(std::uint64_t frame, int width, int height) const
{
	TargetPose p;
	p.centre_x = x_ * width;
	p.centre_y = y_ * height;
	p.angle_rad = angle_deg_ * kPi / 180.0;
	double side = size_;
	if (from_ > 0.0) {
		/* Distance falls linearly, so 1/side does. */
		const double s = std::clamp((static_cast<double>(frame) - start_) / frames_, 0.0, 1.0);
		side = 1.0 / (1.0 / from_ + s * (1.0 / size_ - 1.0 / from_));
	}
	p.side_px = side * height;
	return p;
}

void TargetScript::corners(std::uint64_t frame, int width, int height, double inset,
			   double out[8]) const
{
	const TargetPose p = pose(frame, width, height);
	const double h = p.side_px * (0.5 - inset);
	/* Bottom-left, bottom-right, top-right, top-left; y grows downwards. */
	const double local[8] = {-h, h, h, h, h, -h, -h, -h};
	const double c = std::cos(p.angle_rad), s = std::sin(p.angle_rad);
	for (int i = 0; i < 4; i++) {
		const double lx = local[2 * i], ly = local[2 * i + 1];
		/* Counter-clockwise on screen with y down: rotate by −angle in maths axes. */
		out[2 * i] = p.centre_x + c * lx + s * ly;
		out[2 * i + 1] = p.centre_y - s * lx + c * ly;
	}
}

bool TargetScript::operator==(const TargetScript &o) const
{
	return active_ == o.active_ && family_ == o.family_ && id_ == o.id_ && x_ == o.x_ &&
	       y_ == o.y_ && size_ == o.size_ && from_ == o.from_ && start_ == o.start_ &&
	       frames_ == o.frames_ && angle_deg_ == o.angle_deg_ &&
	       irradiance_ == o.irradiance_ && black_ == o.black_ && white_ == o.white_;
}

} /* namespace autoexposure::sim */
