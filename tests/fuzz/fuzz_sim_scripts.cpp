/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * The simulator's script parsers (IlluminationScript, MotionPath,
 * TargetScript, all on parse_spec_list). The first byte picks the parser,
 * the rest is the script text. An accepted script is evaluated at frames
 * from 0 to the largest: light factors are never negative, the crop window
 * stays inside its range, a target's corners are finite.
 */
#include <cstdint>
#include <limits>
#include <string>

#include "autoexposure/sim/illumination_script.h"
#include "autoexposure/sim/motion_path.h"
#include "autoexposure/sim/target_script.h"
#include "fuzz_input.h"

namespace sim = autoexposure::sim;

namespace {

const std::uint64_t kFrames[] = { 0, 1, 149, 150, 299, 1000000,
				   std::uint64_t{1} << 40, std::numeric_limits<std::uint64_t>::max() };

void illumination(const std::string &text)
{
	sim::IlluminationScript script;
	std::string error;
	if (!sim::IlluminationScript::parse(text, &script, &error)) {
		FUZZ_CHECK(!error.empty() && script.is_constant());
		return;
	}
	for (const char *layer : { sim::kLayerDaylight, sim::kLayerLamp, sim::kLayerTarget,
				   sim::kLayerAll, "other" }) {
		for (std::uint64_t frame : kFrames) {
			for (double exposure : { 0.0, 1e-6, 0.01, 1.0 }) {
				const double f = script.factor(layer, frame,
							       static_cast<double>(frame) / 30.0,
							       exposure);
				/* inf · 0 of many huge terms can be NaN; never below 0. */
				FUZZ_CHECK(!(f < 0.0));
			}
		}
	}
}

void motion(const std::string &text)
{
	sim::MotionPath path;
	std::string error;
	if (!sim::MotionPath::parse(text, &path, &error)) {
		FUZZ_CHECK(!error.empty() && path == sim::MotionPath());
		return;
	}
	FUZZ_CHECK(path.overscan() >= 1.0 && path.overscan() <= 8.0);
	for (int range : { -1, 0, 1, 7, 640, std::numeric_limits<int>::max() }) {
		for (std::uint64_t frame : kFrames) {
			const int x = path.crop_x(frame, range);
			FUZZ_CHECK(x >= 0 && x <= std::max(range, 0));
		}
	}
}

void target(const std::string &text)
{
	sim::TargetScript script;
	std::string error;
	if (!sim::TargetScript::parse(text, &script, &error)) {
		FUZZ_CHECK(!error.empty() && script == sim::TargetScript());
		return;
	}
	for (std::uint64_t frame : kFrames) {
		for (int size : { 1, 480, 4096 }) {
			double corners[8];
			script.corners(frame, size, size, 0.1, corners);
			for (double c : corners)
				FUZZ_CHECK(std::isfinite(c));
		}
	}
}

} /* namespace */

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
	FuzzInput in(data, size);
	const std::uint32_t which = in.range(0, 2);
	const std::string text = in.rest();
	if (which == 0)
		illumination(text);
	else if (which == 1)
		motion(text);
	else
		target(text);
	return 0;
}
