/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/box_script.h"

#include <algorithm>
#include <vector>

#include "autoexposure/sim/defocus_blur.h"
#include "autoexposure/sim/spec_parser.h"

namespace autoexposure::sim {

namespace {

constexpr double kMaxFrame = 1e9;

void add_square(double cx, double cy, double half, LineSegments *out)
{
	const double x0 = cx - half, x1 = cx + half, y0 = cy - half, y1 = cy + half;
	out->push_back({ x0, y0, x1, y0 });
	out->push_back({ x1, y0, x1, y1 });
	out->push_back({ x1, y1, x0, y1 });
	out->push_back({ x0, y1, x0, y0 });
}

} /* namespace */

bool BoxScript::parse(const std::string &text, BoxScript *script, std::string *error)
{
	BoxScript b;
	auto read_box = [&b](const SpecTerm &, SpecFieldReader &r, std::string *err) {
		b.active_ = true;
		const bool ok = r.number("x", &b.x_, 0.0, 1.0, false, err) &&
				r.number("y", &b.y_, 0.0, 1.0, false, err) &&
				r.number("size", &b.size_m_, 1e-3, 100.0, false, err) &&
				r.number("from", &b.from_m_, 0.05, 1e4, false, err) &&
				r.number("to", &b.to_m_, 0.05, 1e4, false, err) &&
				r.number("start", &b.start_, 0.0, kMaxFrame, false, err) &&
				r.number("frames", &b.frames_, 1.0, kMaxFrame, false, err) &&
				r.number("irradiance", &b.irradiance_, 0.0, 1e6, false, err) &&
				r.number("lamp", &b.lamp_, 0.0, 1e6, false, err) &&
				r.number("white", &b.white_, 0.0, 1.0, false, err) &&
				r.number("black", &b.black_, 0.0, 1.0, false, err);
		if (!ok)
			return false;
		if (!(b.white_ > b.black_)) {
			*err = "box white reflectance must exceed black";
			return false;
		}
		return true;
	};
	if (!parse_none_or_term(text, "object", "box", "none or box,…", read_box, error))
		return false;
	*script = b;
	return true;
}

double BoxScript::depth_m(std::uint64_t frame) const
{
	const double s = std::clamp((static_cast<double>(frame) - start_) / frames_, 0.0, 1.0);
	return from_m_ + s * (to_m_ - from_m_);
}

BoxPose BoxScript::pose(std::uint64_t frame, int width, int height) const
{
	BoxPose p;
	p.depth_m = depth_m(frame);
	p.centre_x = x_ * width - 0.5;
	p.centre_y = y_ * height - 0.5;
	p.side_px = kFocalLengthFrameHeights * height * size_m_ / p.depth_m;
	return p;
}

LineSegments BoxScript::edges(std::uint64_t frame, int width, int height) const
{
	LineSegments out;
	if (!active_)
		return out;
	const BoxPose p = pose(frame, width, height);
	add_square(p.centre_x, p.centre_y, p.side_px / 2, &out);
	add_square(p.centre_x, p.centre_y, p.side_px * kInnerFraction / 2, &out);
	return out;
}

bool BoxScript::operator==(const BoxScript &o) const
{
	return active_ == o.active_ && x_ == o.x_ && y_ == o.y_ && size_m_ == o.size_m_ &&
	       from_m_ == o.from_m_ && to_m_ == o.to_m_ && start_ == o.start_ &&
	       frames_ == o.frames_ && irradiance_ == o.irradiance_ && lamp_ == o.lamp_ &&
	       white_ == o.white_ && black_ == o.black_;
}

} /* namespace autoexposure::sim */
