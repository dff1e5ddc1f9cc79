/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * The simulator's AprilTag target: the script (pose, approach, corners), the
 * pattern from the AprilTag library, the drawing, and the library's own
 * detector finding the drawn tag at the ground-truth corners.
 */
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "autoexposure/sim/frame_renderer.h"
#include "autoexposure/sim/illumination_script.h"
#include "autoexposure/sim/procedural_room_scene.h"
#include "autoexposure/sim/target_script.h"
#include "autoexposure/tags/apriltag_pattern.h"
#include "autoexposure/tags/tag_detector.h"

using namespace autoexposure;
using namespace autoexposure::sim;

namespace {

constexpr int kWidth = 640;
constexpr int kHeight = 480;

TargetScript parse_ok(const std::string &text)
{
	TargetScript t;
	std::string error;
	EXPECT_TRUE(TargetScript::parse(text, &t, &error)) << text << ": " << error;
	return t;
}

TEST(TargetScript, ParsesAndRejects)
{
	EXPECT_FALSE(parse_ok("none").active());
	const TargetScript t = parse_ok("tag,id=3,x=0.25,y=0.75,size=0.5");
	EXPECT_TRUE(t.active());
	EXPECT_EQ(t.id(), 3);
	EXPECT_EQ(t.family(), "tag36h11");
	const TargetPose p = t.pose(0, kWidth, kHeight);
	EXPECT_DOUBLE_EQ(p.centre_x, 160.0);
	EXPECT_DOUBLE_EQ(p.centre_y, 360.0);
	EXPECT_DOUBLE_EQ(p.side_px, 240.0);

	TargetScript kept = t;
	std::string error;
	for (const char *bad : {"tag,colour=red", "tag,id=1.5", "tag,white=0.1,black=0.2",
				"tag,family=qr", "tag,size=0", "square", "tag;tag", "tag,x=2"}) {
		EXPECT_FALSE(TargetScript::parse(bad, &kept, &error)) << bad;
		EXPECT_FALSE(error.empty()) << bad;
		error.clear();
	}
	EXPECT_EQ(kept, t); /* untouched by the failures */
}

/* An approach at constant speed: 1/side falls linearly from 1/from to 1/size. */
TEST(TargetScript, ApproachGrowsLikeAClosingCamera)
{
	const TargetScript t = parse_ok("tag,from=0.02,size=0.5,start=10,frames=100");
	EXPECT_NEAR(t.pose(0, kWidth, kHeight).side_px, 0.02 * kHeight, 1e-9);
	EXPECT_NEAR(t.pose(10, kWidth, kHeight).side_px, 0.02 * kHeight, 1e-9);
	EXPECT_NEAR(t.pose(110, kWidth, kHeight).side_px, 0.5 * kHeight, 1e-9);
	EXPECT_NEAR(t.pose(500, kWidth, kHeight).side_px, 0.5 * kHeight, 1e-9);
	/* Halfway in distance: 1/side = (1/0.02 + 1/0.5) / 2 = 26 → side 1/26 of the height. */
	EXPECT_NEAR(t.pose(60, kWidth, kHeight).side_px, kHeight / 26.0, 1e-9);
	double last = 0.0;
	for (std::uint64_t n = 10; n <= 110; n += 5) {
		const double side = t.pose(n, kWidth, kHeight).side_px;
		EXPECT_GT(side, last);
		last = side;
	}
}

TEST(TargetScript, CornersAreTheOutlineInAprilTagOrder)
{
	const TargetScript t = parse_ok("tag,size=0.5");
	double c[8];
	t.corners(0, kWidth, kHeight, 0.1, c);
	/* side 240 px, outline 0.1 in: ±96 px about (320, 240); bottom-left first. */
	const double want[8] = {224, 336, 416, 336, 416, 144, 224, 144};
	for (int i = 0; i < 8; i++)
		EXPECT_NEAR(c[i], want[i], 1e-9) << i;

	const TargetScript r = parse_ok("tag,size=0.5,angle=90");
	r.corners(0, kWidth, kHeight, 0.1, c);
	/* A quarter turn counter-clockwise on screen: bottom-left goes to bottom-right. */
	EXPECT_NEAR(c[0], 416, 1e-9);
	EXPECT_NEAR(c[1], 336, 1e-9);
}

TEST(AprilTagPattern, ComesFromTheLibrary)
{
	TargetPattern p;
	std::string error;
	ASSERT_TRUE(tags::apriltag_pattern("tag36h11", 0, &p, &error)) << error;
	ASSERT_EQ(p.cells.rows, 10);
	ASSERT_EQ(p.cells.cols, 10);
	EXPECT_NEAR(p.border_inset, 0.1, 1e-12);
	/* White ring outside, black border inside it. */
	for (int i = 0; i < 10; i++) {
		EXPECT_EQ(p.cells.at<std::uint8_t>(0, i), 255);
		EXPECT_EQ(p.cells.at<std::uint8_t>(9, i), 255);
	}
	for (int i = 1; i < 9; i++) {
		EXPECT_EQ(p.cells.at<std::uint8_t>(1, i), 0);
		EXPECT_EQ(p.cells.at<std::uint8_t>(i, 1), 0);
	}
	TargetPattern other;
	ASSERT_TRUE(tags::apriltag_pattern("tag36h11", 1, &other, &error));
	EXPECT_GT(cv::norm(p.cells, other.cells, cv::NORM_L1), 0.0);
	EXPECT_FALSE(tags::apriltag_pattern("tag36h11", 100000, &p, &error));
	EXPECT_FALSE(tags::apriltag_pattern("qr", 0, &p, &error));
}

std::vector<tags::TagDetection> detect(const cv::Mat &gray)
{
	std::string error;
	auto detector = tags::TagDetector::create(tags::TagDetectorOptions{}, &error);
	EXPECT_TRUE(detector) << error;
	return detector ? detector->detect(gray) : std::vector<tags::TagDetection>{};
}

/* Largest corner distance, over the four rotations of the corner order. */
double corner_error(const double a[8], const double b[8])
{
	double best = 1e9;
	for (int rot = 0; rot < 4; rot++) {
		double worst = 0.0;
		for (int k = 0; k < 4; k++) {
			const int j = (k + rot) % 4;
			worst = std::max(worst, std::hypot(a[2 * k] - b[2 * j], a[2 * k + 1] - b[2 * j + 1]));
		}
		best = std::min(best, worst);
	}
	return best;
}

cv::Mat render(FrameRenderer &r, std::uint64_t index, double exposure_us)
{
	cv::Mat frame(r.format().height, r.format().width, CV_8UC1);
	FrameRequest req;
	req.index = index;
	req.time_s = index / 30.0;
	req.settings = {exposure_us, 0.0, 0.5};
	r.render(req, frame.data, static_cast<std::ptrdiff_t>(frame.step));
	return frame;
}

FrameRenderer tag_renderer(const std::string &script, int id = 7)
{
	FrameRenderer r(std::make_shared<ProceduralRoomScene>());
	r.set_format({OutputFormat::Gray8, kWidth, kHeight});
	TargetPattern p;
	std::string error;
	EXPECT_TRUE(tags::apriltag_pattern("tag36h11", id, &p, &error)) << error;
	r.set_target(parse_ok(script), p);
	return r;
}

/* The exposure at which the tag's white cells read about 70 % of range. */
double exposure_for_tag(FrameRenderer &r, std::uint64_t index)
{
	double corners[8];
	r.target_corners(index, corners);
	double best_us = 1000.0, best_err = 1e9;
	for (double us = 100.0; us <= 1e6; us *= 1.25) {
		const cv::Mat f = render(r, index, us);
		/* The white ring: just outside the outline's top-left corner. */
		const double v = f.at<std::uint8_t>(static_cast<int>(corners[7]) - 2,
						   static_cast<int>(corners[6]) - 2) / 255.0;
		if (std::fabs(v - 0.7) < best_err) {
			best_err = std::fabs(v - 0.7);
			best_us = us;
		}
	}
	return best_us;
}

TEST(SimTarget, DrawnTagIsDetectedAtTheGroundTruthCorners)
{
	for (const char *script : {"tag,size=0.4", "tag,size=0.15,x=0.3,y=0.6,angle=20"}) {
		FrameRenderer r = tag_renderer(script);
		const double us = exposure_for_tag(r, 0);
		const std::vector<tags::TagDetection> found = detect(render(r, 0, us));
		ASSERT_EQ(found.size(), 1u) << script << " at " << us << " µs";
		EXPECT_EQ(found[0].id, 7);
		double truth[8];
		ASSERT_TRUE(r.target_corners(0, truth));
		EXPECT_LT(corner_error(found[0].corners, truth), 1.0) << script;
	}
}

TEST(SimTarget, TargetLightFollowsItsLayer)
{
	FrameRenderer r = tag_renderer("tag,size=0.4");
	IlluminationScript dim;
	std::string error;
	ASSERT_TRUE(IlluminationScript::parse("constant,layer=target,factor=0.25", &dim, &error))
		<< error;
	double c[8];
	r.target_corners(0, c);
	const cv::Rect inside(static_cast<int>(c[6]), static_cast<int>(c[7]),
			      static_cast<int>(c[2] - c[6]), static_cast<int>(c[3] - c[7]));
	const double bright = cv::mean(render(r, 0, 20000.0)(inside))[0];
	r.set_illumination(dim);
	const double dimmed = cv::mean(render(r, 0, 20000.0)(inside))[0];
	/* A quarter of the light, a quarter of the signal (well below clipping). */
	ASSERT_LT(bright, 200.0);
	EXPECT_NEAR(dimmed / bright, 0.25, 0.03);
}

/* Far away the tag is 5 px and undetectable; close it is found. */
TEST(SimTarget, ApproachFromFarAway)
{
	FrameRenderer r = tag_renderer("tag,from=0.01,size=0.4,frames=100");
	EXPECT_NEAR(r.target().pose(0, kWidth, kHeight).side_px, 4.8, 1e-9);
	EXPECT_TRUE(detect(render(r, 0, exposure_for_tag(r, 100))).empty());
	EXPECT_EQ(detect(render(r, 100, exposure_for_tag(r, 100))).size(), 1u);
}

TEST(SimTarget, NoTargetWithoutAPattern)
{
	FrameRenderer r(std::make_shared<ProceduralRoomScene>());
	r.set_format({OutputFormat::Gray8, kWidth, kHeight});
	r.set_target(parse_ok("tag"), TargetPattern{});
	double c[8];
	EXPECT_FALSE(r.target_corners(0, c));
	EXPECT_FALSE(r.target().active());
}

} /* namespace */
