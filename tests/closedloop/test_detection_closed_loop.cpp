/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * The drone experiment of the thesis (§4.3) replayed on the simulator: an
 * AprilTag in the shade with the rising sun in view (backlit), the camera
 * approaching it from far (the tag ~15 px) to closer, control delay 3. The AprilTag
 * detector runs on every frame and its boxes reach the controller one frame
 * later, as the apriltag element's upstream event does. Criterion (issue 4):
 * detection-focus detects the tag in ≥ 1.3× as many frames as mean, and in
 * at least as many as every gradient method.
 *
 * Prints a markdown table (detection ratio, smallest detected tag area) to
 * stdout for docs/benchmarks.md.
 */
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "autoexposure/controller.h"
#include "autoexposure/sim/closed_loop.h"
#include "autoexposure/sim/illumination_script.h"
#include "autoexposure/sim/procedural_room_scene.h"
#include "autoexposure/tags/apriltag_pattern.h"
#include "autoexposure/tags/tag_detector.h"

using namespace autoexposure;
using namespace autoexposure::sim;

namespace {

constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr unsigned kControlDelay = 3;
constexpr int kFrames = 200;
constexpr int kTagId = 0;
constexpr std::uint32_t kSeed = 5;

struct Scenario {
	const char *name;
	const char *target;
	const char *illumination;
	bool criterion; /* issue 4's detection-ratio criterion applies */
};

/*
 * The builtin room at dawn: the tag hangs in the shade below the window
 * (its white reads 0.04, the room's median 0.18) while the sun rises behind
 * the window by 8 stops. Mean metering follows the sky and loses the tag
 * until the camera is close. The criterion applies to the first scenario;
 * the others are reported for comparison.
 */
const Scenario kScenarios[] = {
	{"backlit approach, sunrise",
	 "tag,id=0,x=0.24,y=0.62,from=0.04,size=0.2,frames=200,irradiance=0.05",
	 "sunrise,layer=daylight,frames=100,stops=8,start=20", true},
	{"backlit approach, sunset",
	 "tag,id=0,x=0.24,y=0.62,from=0.04,size=0.2,frames=200,irradiance=0.05",
	 "sunset,layer=daylight,frames=100,stops=8,start=20", false},
	{"tag in front of the window, sunrise",
	 "tag,id=0,x=0.24,y=0.3,from=0.04,size=0.2,frames=200,irradiance=0.2",
	 "sunrise,layer=daylight,frames=100,stops=6,start=20", false},
};

const Algorithm kAlgorithms[] = {
	Algorithm::Mean,          Algorithm::DetectionFocus, Algorithm::GammaLinear,
	Algorithm::GammaNonlinear, Algorithm::GradientAscent, Algorithm::NoiseAware,
};

struct LoopResult {
	int detected = 0;
	int first_detected = -1;
	double smallest_area_px2 = 0.0;
	double mean_tag_level = 0.0; /* mean of the tag's outline region, 0..1, over the run */
};

ExposureLimits limits()
{
	ExposureLimits l;
	l.exposure_min_us = 10.0;
	l.exposure_max_us = 33000.0;
	l.gain_min_db = 0.0;
	l.gain_max_db = 24.0;
	return l;
}

LoopResult run(const Scenario &scenario, Algorithm algorithm)
{
	LoopResult r;
	SimulatedCamera camera(std::make_shared<ProceduralRoomScene>(), kWidth, kHeight, kSeed);
	std::string error;
	TargetScript script;
	TargetPattern pattern;
	EXPECT_TRUE(TargetScript::parse(scenario.target, &script, &error)) << error;
	EXPECT_TRUE(tags::apriltag_pattern(script.family(), script.id(), &pattern, &error)) << error;
	camera.renderer().set_target(script, pattern);
	IlluminationScript light;
	EXPECT_TRUE(IlluminationScript::parse(scenario.illumination, &light, &error)) << error;
	camera.renderer().set_illumination(light);

	std::unique_ptr<Controller> controller = create_controller(algorithm, &error);
	auto detector = tags::TagDetector::create(tags::TagDetectorOptions{}, &error);
	EXPECT_TRUE(controller && detector) << error;
	if (!controller || !detector)
		return r;
	controller->set_target(0.4);

	/* What the detector said about the previous frame. */
	TargetList targets;
	LoopOptions options;
	options.control_delay = kControlDelay;
	options.frames = kFrames;
	options.limits = limits();
	options.targets = &targets;
	double level_sum = 0.0;
	auto observe = [&](const FrameContext &ctx, const ControllerOutput &) {
		const cv::Mat frame(kHeight, kWidth, CV_8UC1, const_cast<std::uint8_t *>(ctx.image->data),
				    static_cast<std::size_t>(ctx.image->stride_bytes));
		double truth[8];
		camera.renderer().target_corners(ctx.frame, truth);
		const cv::Rect box(static_cast<int>(truth[6]), static_cast<int>(truth[7]),
				   std::max(1, static_cast<int>(truth[2] - truth[6])),
				   std::max(1, static_cast<int>(truth[3] - truth[7])));
		level_sum += cv::mean(frame(box & cv::Rect(0, 0, kWidth, kHeight)))[0] / 255.0;

		targets.clear();
		for (const tags::TagDetection &d : detector->detect(frame)) {
			if (d.id != kTagId)
				continue;
			targets.push_back(d.to_target(kWidth, kHeight));
			if (r.detected == 0 || d.area_px2() < r.smallest_area_px2)
				r.smallest_area_px2 = d.area_px2();
		}
		if (!targets.empty()) {
			r.detected++;
			if (r.first_detected < 0)
				r.first_detected = static_cast<int>(ctx.frame);
		}
	};
	run_closed_loop(camera, *controller, ExposureSettings{10000.0, 0.0, 0.0}, options, observe);
	r.mean_tag_level = level_sum / kFrames;
	return r;
}

TEST(DetectionClosedLoop, DetectionFocusKeepsTheBacklitTag)
{
	std::printf("\n| scenario | algorithm | detection ratio | first detected (frame) | "
		    "smallest detected tag (px²) | mean tag level |\n|---|---|---|---|---|---|\n");
	for (const Scenario &scenario : kScenarios) {
		std::map<Algorithm, LoopResult> runs;
		for (Algorithm a : kAlgorithms) {
			runs[a] = run(scenario, a);
			const LoopResult &r = runs[a];
			std::printf("| %s | %s | %.3f | %d | %.0f | %.3f |\n", scenario.name,
				    algorithm_name(a), static_cast<double>(r.detected) / kFrames,
				    r.first_detected, r.smallest_area_px2, r.mean_tag_level);
			std::fflush(stdout);
		}
		if (!scenario.criterion)
			continue;
		const int focus = runs[Algorithm::DetectionFocus].detected;
		EXPECT_GE(focus, 1.3 * runs[Algorithm::Mean].detected)
			<< scenario.name << ": detection-focus " << focus << " frames, mean "
			<< runs[Algorithm::Mean].detected;
		for (Algorithm a : {Algorithm::GammaLinear, Algorithm::GammaNonlinear,
				    Algorithm::GradientAscent, Algorithm::NoiseAware})
			EXPECT_GE(focus, runs[a].detected)
				<< scenario.name << ": detection-focus " << focus << " frames, "
				<< algorithm_name(a) << " " << runs[a].detected;
	}
}

} /* namespace */
