/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Ground-truth lines, pan jumps, the lamp switch and the paper's six cases. */
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "autoexposure/sim/defocus_blur.h"
#include "autoexposure/sim/frame_renderer.h"
#include "autoexposure/sim/illumination_script.h"
#include "autoexposure/sim/motion_path.h"
#include "autoexposure/sim/paper_cases.h"
#include "autoexposure/sim/procedural_room_scene.h"
#include "autoexposure/sim/scene_lines.h"

using namespace autoexposure;
using namespace autoexposure::sim;

namespace {

constexpr double kPi = 3.14159265358979323846;

cv::Mat render(FrameRenderer &r, std::uint64_t frame, double focus = 0.5,
	       double exposure_us = 10000.0)
{
	cv::Mat m(r.format().height, r.format().width, CV_8UC1);
	FrameRequest req;
	req.index = frame;
	req.time_s = frame / 30.0;
	req.settings.exposure_us = exposure_us;
	req.settings.focus = focus;
	r.render(req, m.data, static_cast<std::ptrdiff_t>(m.step));
	return m;
}

std::unique_ptr<FrameRenderer> case_renderer(const std::string &name, int w = 640, int h = 480)
{
	const PaperCase *c = find_paper_case(name);
	EXPECT_TRUE(c) << name;
	if (!c)
		return nullptr;
	std::string error;
	auto r = make_paper_case_renderer(*c, { OutputFormat::Gray8, w, h }, &error);
	EXPECT_TRUE(r) << error;
	return r;
}

double length(const LineSegment &s)
{
	return std::hypot(s.x1_px - s.x0_px, s.y1_px - s.y0_px);
}

/*
 * The fraction of points along @p s (2 px apart, 3 px clear of the ends)
 * where the gradient magnitude within 1 px is at least @p threshold.
 */
double on_edge_fraction(const cv::Mat &magnitude, const LineSegment &s, double threshold)
{
	const double len = length(s);
	int hits = 0, n = 0;
	for (double t = 3.0; t <= len - 3.0; t += 2.0) {
		const double x = s.x0_px + (s.x1_px - s.x0_px) * t / len;
		const double y = s.y0_px + (s.y1_px - s.y0_px) * t / len;
		float best = 0.0f;
		for (int dy = -1; dy <= 1; dy++)
			for (int dx = -1; dx <= 1; dx++) {
				const int xi = static_cast<int>(std::lround(x)) + dx;
				const int yi = static_cast<int>(std::lround(y)) + dy;
				if (xi >= 0 && yi >= 0 && xi < magnitude.cols && yi < magnitude.rows)
					best = std::max(best, magnitude.at<float>(yi, xi));
			}
		hits += best >= threshold;
		n++;
	}
	return n ? static_cast<double>(hits) / n : 1.0;
}

cv::Mat gradient_magnitude(const cv::Mat &gray)
{
	cv::Mat dx, dy, mag;
	cv::Sobel(gray, dx, CV_32F, 1, 0);
	cv::Sobel(gray, dy, CV_32F, 0, 1);
	cv::magnitude(dx, dy, mag);
	return mag;
}

/*
 * Checks that the lines at least 20 px long lie on strong edges: at one of
 * three exposures a decade apart (a line may be clipped or too dark at one),
 * |Sobel| ≥ max(50, 8 × the frame's median) within 1 px along 80 % of it.
 */
void check_lines_on_edges(FrameRenderer &r, std::uint64_t frame, const char *what,
			  double focus = 0.5)
{
	std::vector<cv::Mat> mags;
	std::vector<double> thresholds;
	for (double exposure_us : { 300.0, 3000.0, 30000.0 }) {
		mags.push_back(gradient_magnitude(render(r, frame, focus, exposure_us)));
		std::vector<float> all(mags.back().begin<float>(), mags.back().end<float>());
		std::nth_element(all.begin(), all.begin() + all.size() / 2, all.end());
		/* Canny's low threshold in the paper's evaluation is 50 (on Sobel of 8-bit). */
		thresholds.push_back(std::max(50.0, 8.0 * all[all.size() / 2]));
	}
	int long_lines = 0, on_edges = 0;
	for (const LineSegment &s : r.ground_truth_lines(frame)) {
		EXPECT_GE(std::min(s.x0_px, s.x1_px), -0.5 - 1e-9);
		EXPECT_LE(std::max(s.x0_px, s.x1_px), r.format().width - 0.5 + 1e-9);
		EXPECT_GE(std::min(s.y0_px, s.y1_px), -0.5 - 1e-9);
		EXPECT_LE(std::max(s.y0_px, s.y1_px), r.format().height - 0.5 + 1e-9);
		if (length(s) < 20.0)
			continue;
		long_lines++;
		double fraction = 0.0;
		for (std::size_t i = 0; i < mags.size(); i++)
			fraction = std::max(fraction, on_edge_fraction(mags[i], s, thresholds[i]));
		on_edges += fraction >= 0.8;
		if (fraction < 0.8)
			std::printf("[ lines    ]   off edges: (%.1f, %.1f)-(%.1f, %.1f), %.0f %% on\n",
				    s.x0_px, s.y0_px, s.x1_px, s.y1_px, 100.0 * fraction);
	}
	std::printf("[ lines    ] %s frame %llu: %d of %d lines >= 20 px on edges\n", what,
		    static_cast<unsigned long long>(frame), on_edges, long_lines);
	EXPECT_GE(long_lines, 40) << what;
	EXPECT_GE(on_edges, 0.9 * long_lines) << what;
}

} /* namespace */

TEST(SceneLines, ClipAndSubtract)
{
	LineSegment out;
	ASSERT_TRUE(clip_segment({ -10, 5, 30, 5 }, 0, 0, 20, 10, &out));
	EXPECT_DOUBLE_EQ(out.x0_px, 0.0);
	EXPECT_DOUBLE_EQ(out.x1_px, 20.0);
	EXPECT_FALSE(clip_segment({ -10, 15, 30, 15 }, 0, 0, 20, 10, &out));
	/* The diagonal (0,0)–(10,10) inside [2,8]² from t = 0.2 to 0.8. */
	LineSegments pieces;
	subtract_rect({ 0, 0, 10, 10 }, 2, 2, 8, 8, &pieces);
	ASSERT_EQ(pieces.size(), 2u);
	EXPECT_DOUBLE_EQ(pieces[0].x1_px, 2.0);
	EXPECT_DOUBLE_EQ(pieces[1].x0_px, 8.0);
	pieces.clear();
	subtract_rect({ 0, 20, 10, 20 }, 2, 2, 8, 8, &pieces);
	ASSERT_EQ(pieces.size(), 1u);
}

/* The room's ground-truth lines lie on strong image edges, at several sizes. */
TEST(GroundTruthLines, RoomLinesLandOnEdges)
{
	for (cv::Size size : { cv::Size(640, 480), cv::Size(1280, 800) }) {
		auto r = case_renderer("normal", size.width, size.height);
		ASSERT_TRUE(r);
		check_lines_on_edges(*r, 0, (std::to_string(size.width) + "x" + std::to_string(size.height)).c_str());
	}
}

TEST(GroundTruthLines, NoLinesForSceneWithoutThem)
{
	class Flat : public SceneSource
	{
	public:
		std::string description() const override { return "flat"; }
		SceneLayers render(int w, int h) const override
		{
			return { { kLayerDaylight, cv::Mat(h, w, CV_32FC3, cv::Scalar::all(0.18)) } };
		}
	};
	FrameRenderer r(std::make_shared<Flat>());
	r.set_format({ OutputFormat::Gray8, 320, 240 });
	EXPECT_TRUE(r.ground_truth_lines(0).empty());
}

/* Pans move the image and the lines by f · tan 10° every 25 frames. */
TEST(GroundTruthLines, PanMovesLinesWithTheImage)
{
	auto r = case_renderer("pan-tilt");
	ASSERT_TRUE(r);
	/* f = 1.2 · 480 = 576 px; 576 · tan 10° = 101.57 px → the window moves 102 px. */
	const double jump = 1.2 * 480 * std::tan(10.0 * kPi / 180.0);
	EXPECT_NEAR(jump, 101.565, 1e-3);
	const LineSegments a = r->ground_truth_lines(0), b = r->ground_truth_lines(24),
			   c = r->ground_truth_lines(25);
	ASSERT_EQ(a.size(), b.size());
	for (std::size_t i = 0; i < a.size(); i++)
		EXPECT_DOUBLE_EQ(a[i].x0_px, b[i].x0_px) << "still between pans";
	/* The longest vertical line of frame 0 and where it went. */
	double shift_found = 0.0;
	for (const LineSegment &s : a) {
		if (s.x0_px != s.x1_px || length(s) < 100.0 || s.x0_px < 150.0)
			continue;
		for (const LineSegment &t : c)
			if (t.x0_px == t.x1_px && std::fabs(t.y0_px - s.y0_px) < 1e-9 &&
			    std::fabs(t.y1_px - s.y1_px) < 1e-9 && std::fabs(s.x0_px - t.x0_px - 102.0) < 1e-9)
				shift_found = s.x0_px - t.x0_px;
	}
	EXPECT_DOUBLE_EQ(shift_found, 102.0);

	/* The image moved with them: frame 25 column x is frame 0 column x + 102. */
	const cv::Mat f0 = render(*r, 0), f25 = render(*r, 25);
	EXPECT_LT(cv::norm(f0.colRange(102, 640), f25.colRange(0, 538), cv::NORM_L1) / (538.0 * 480),
		  3.0) << "only noise differs";
	check_lines_on_edges(*r, 75, "pan-tilt");
}

TEST(PaperCases, SixCasesOfHundredFrames)
{
	const std::vector<std::string> names = { "normal", "pan-tilt", "test-focus", "test-exposure",
						 "pan-tilt+test-exposure", "test-focus+test-exposure" };
	ASSERT_EQ(paper_cases().size(), names.size());
	for (std::size_t i = 0; i < names.size(); i++) {
		EXPECT_EQ(paper_cases()[i].name, names[i]);
		EXPECT_EQ(paper_cases()[i].frames, 100);
		EXPECT_TRUE(case_renderer(names[i]));
	}
	EXPECT_EQ(find_paper_case("fast"), nullptr);
	EXPECT_NE(paper_case_names().find("test-focus+test-exposure"), std::string::npos);

	PaperCase broken = paper_cases()[0];
	broken.motion = "spin";
	std::string error;
	FrameRenderer r(std::make_shared<ProceduralRoomScene>());
	EXPECT_FALSE(apply_paper_case(broken, &r, &error));
	EXPECT_NE(error.find("spin"), std::string::npos) << error;
}

/* Normal: nothing moves or changes. */
TEST(PaperCases, NormalStaysStill)
{
	auto r = case_renderer("normal");
	ASSERT_TRUE(r);
	EXPECT_EQ(r->ground_truth_lines(0).size(), r->ground_truth_lines(99).size());
	EXPECT_NEAR(cv::mean(render(*r, 0))[0], cv::mean(render(*r, 60))[0], 0.2);
}

/* The desk lamp is on for frames 0–24 and 50–74, off for 25–49 and 75–99. */
TEST(PaperCases, LampSwitchesOnAndOff)
{
	for (const char *name : { "test-exposure", "pan-tilt+test-exposure", "test-focus+test-exposure" }) {
		auto r = case_renderer(name);
		ASSERT_TRUE(r);
		/* The wall around the lamp (x 320 + 0.18 · 480 ≈ 406, y ≈ 0.5 · 480) at 3 ms. */
		const cv::Rect near_lamp(380, 220, 50, 30);
		auto lit = [&](std::uint64_t f) { return cv::mean(render(*r, f, 0.5, 3000.0)(near_lamp))[0]; };
		const double on0 = lit(10), off0 = lit(30), on1 = lit(60), off1 = lit(90);
		EXPECT_GT(on0, off0 + 10.0) << name;
		EXPECT_GT(on1, off1 + 10.0) << name;
		std::printf("[ lamp     ] %s: near the lamp %.1f on, %.1f off (8-bit mean, 3 ms)\n",
			    name, on0, off0);
	}
	IlluminationScript s;
	std::string error;
	ASSERT_TRUE(IlluminationScript::parse("square,layer=lamp,period=50,on=2,off=0.5,start=10", &s, &error))
		<< error;
	EXPECT_DOUBLE_EQ(s.factor(kLayerLamp, 9, 0.0, 0.0), 0.5);
	EXPECT_DOUBLE_EQ(s.factor(kLayerLamp, 10, 0.0, 0.0), 2.0);
	EXPECT_DOUBLE_EQ(s.factor(kLayerLamp, 34, 0.0, 0.0), 2.0);
	EXPECT_DOUBLE_EQ(s.factor(kLayerLamp, 35, 0.0, 0.0), 0.5);
	EXPECT_DOUBLE_EQ(s.factor(kLayerLamp, 60, 0.0, 0.0), 2.0);
	EXPECT_DOUBLE_EQ(s.factor(kLayerDaylight, 35, 0.0, 0.0), 1.0);
	EXPECT_FALSE(IlluminationScript::parse("square,period=1", &s, &error));
}

/* The box comes from 1.9 m to 1.1 m: it grows, and its best focus moves from ≈ 0.53 to ≈ 0.91. */
TEST(PaperCases, BoxApproachesAndNeedsRefocusing)
{
	for (const char *name : { "test-focus", "test-focus+test-exposure" }) {
		auto r = case_renderer(name);
		ASSERT_TRUE(r);
		ASSERT_TRUE(r->box().active());
		EXPECT_DOUBLE_EQ(r->box().depth_m(0), 1.9);
		EXPECT_DOUBLE_EQ(r->box().depth_m(99), 1.1);
		const BoxPose far = r->box().pose(0, 640, 480), near = r->box().pose(99, 640, 480);
		/* 1.2 · 480 · 0.3 / 1.9 = 90.9 px and / 1.1 = 157.1 px. */
		EXPECT_NEAR(far.side_px, 90.947, 1e-3);
		EXPECT_NEAR(near.side_px, 157.091, 1e-3);

		/* The box's outline is in the ground truth, and the wall lines behind it are cut. */
		const LineSegments lines = r->ground_truth_lines(99);
		int box_edges = 0;
		const double half = near.side_px / 2;
		for (const LineSegment &s : lines) {
			const double mx = (s.x0_px + s.x1_px) / 2, my = (s.y0_px + s.y1_px) / 2;
			const bool inside = std::fabs(mx - near.centre_x) < half - 1e-6 &&
					    std::fabs(my - near.centre_y) < half - 1e-6;
			const bool outline = std::fabs(length(s) - near.side_px) < 1e-6 ||
					     std::fabs(length(s) - near.side_px / 2) < 1e-6;
			box_edges += outline;
			if (!outline) {
				EXPECT_FALSE(inside) << "a scene line behind the box";
			}
		}
		EXPECT_EQ(box_edges, 8) << name;

		/* Sharp at its own focus, soft at the wall's; the wall the other way round. */
		auto box_edge_strength = [&](double focus) {
			const cv::Mat mag = gradient_magnitude(render(*r, 99, focus, 10000.0));
			const LineSegments edges = r->box().edges(99, 640, 480);
			double sum = 0.0;
			for (std::size_t i = 4; i < 8; i++) /* the inner dark square */
				sum += on_edge_fraction(mag, edges[i], 50.0);
			return sum / 4;
		};
		const double at_box = box_edge_strength(focus_for_depth(1.1));
		const double at_wall = box_edge_strength(0.5);
		EXPECT_GE(at_box, 0.9) << name;
		EXPECT_LE(at_wall, 0.2) << name;
		check_lines_on_edges(*r, 0, name);
	}
}
