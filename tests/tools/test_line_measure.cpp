/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * The line evaluation of paper 000 (tools/bench/line_measure): segments to
 * (ρ, θ) by hand-computed values, eq. 11's match across the θ wrap, the
 * accumulator against cv::HoughLines' votes, the 5×5 peaks against its
 * four-neighbour peaks, N_det / N_cor on synthetic frames with known
 * edges (sharp, rotated, defocused, with wrong ground truth), and the CPU
 * time of one 640×480 frame (printed, not judged).
 */
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <utility>
#include <cmath>
#include <cstdio>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "autoexposure/sim/closed_loop.h"
#include "autoexposure/sim/scene_source.h"
#include "bench/line_measure.h"

using namespace autoexposure;
using namespace autoexposure::bench;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kRhoTolerancePx = 1.0;
constexpr double kThetaTolerance = 1.15 * kDeg;

TEST(PolarLineOfSegment, VerticalHorizontalAndDiagonal)
{
	/* Pixel centres at whole numbers: column 100 is x = 100. */
	PolarLine v = polar_line_of_segment(100.0, 0.0, 100.0, 479.0);
	EXPECT_NEAR(v.theta_rad, 0.0, 1e-12);
	EXPECT_NEAR(v.rho_px, 100.0, 1e-12);
	/* Drawn the other way round: the same line. */
	v = polar_line_of_segment(100.0, 479.0, 100.0, 0.0);
	EXPECT_NEAR(v.theta_rad, 0.0, 1e-12);
	EXPECT_NEAR(v.rho_px, 100.0, 1e-12);

	const PolarLine h = polar_line_of_segment(0.0, 50.0, 639.0, 50.0);
	EXPECT_NEAR(h.theta_rad, kPi / 2, 1e-12);
	EXPECT_NEAR(h.rho_px, 50.0, 1e-12);

	/* x + y = 100: θ = 45°, ρ = 100 / √2 = 70.7107. */
	const PolarLine d = polar_line_of_segment(100.0, 0.0, 0.0, 100.0);
	EXPECT_NEAR(d.theta_rad, kPi / 4, 1e-12);
	EXPECT_NEAR(d.rho_px, 70.7107, 1e-4);

	/* Through the origin pixel, falling to the right: θ = 135°, ρ = 0. */
	const PolarLine o = polar_line_of_segment(0.0, 0.0, 10.0, 10.0);
	EXPECT_NEAR(o.theta_rad, 3 * kPi / 4, 1e-12);
	EXPECT_NEAR(o.rho_px, 0.0, 1e-12);

	/* y = x − 100 seen from the right: θ = 135°, ρ = x cos θ + y sin θ at (100, 0) = −70.7107. */
	const PolarLine n = polar_line_of_segment(100.0, 0.0, 200.0, 100.0);
	EXPECT_NEAR(n.theta_rad, 3 * kPi / 4, 1e-12);
	EXPECT_NEAR(n.rho_px, -70.7107, 1e-4);
}

TEST(LinesMatch, ToleranceBoundsAndTheWrapAtPi)
{
	const PolarLine a{100.0, 10 * kDeg, 0};
	EXPECT_TRUE(lines_match(a, {101.0, 10 * kDeg, 0}, kRhoTolerancePx, kThetaTolerance));
	EXPECT_FALSE(lines_match(a, {101.01, 10 * kDeg, 0}, kRhoTolerancePx, kThetaTolerance));
	EXPECT_TRUE(lines_match(a, {100.0, 11.1 * kDeg, 0}, kRhoTolerancePx, kThetaTolerance));
	EXPECT_FALSE(lines_match(a, {100.0, 11.2 * kDeg, 0}, kRhoTolerancePx, kThetaTolerance));

	/* Nearly vertical either side of θ = 0: (100, 0.3°) is (−100, 180.3°) ≈ (−100, 179.7°)'s neighbour. */
	const PolarLine left{100.0, 0.3 * kDeg, 0};
	const PolarLine right{-100.5, 179.5 * kDeg, 0};
	EXPECT_TRUE(lines_match(left, right, kRhoTolerancePx, kThetaTolerance));
	EXPECT_TRUE(lines_match(right, left, kRhoTolerancePx, kThetaTolerance));
	/* Without the sign flip they are far apart. */
	EXPECT_FALSE(lines_match(left, {100.5, 179.5 * kDeg, 0}, kRhoTolerancePx, kThetaTolerance));
}

TEST(LinesMatch, GroundTruthRhoTakenAtTheDetectedTheta)
{
	/* y = 400 from x = 100 to 600, anchored at (350, 400); the accumulator's nearest
	 * θ is row 78, 89.7°: there the segment has ρ = 350 sin 0.3° + 400 cos 0.3°
	 * = 1.832586 + 399.994517 = 401.827103. */
	const PolarLine truth = polar_line_of_segment(100, 400, 600, 400);
	EXPECT_NEAR(truth.anchor_x_px, 350.0, 1e-12);
	EXPECT_NEAR(truth.anchor_y_px, 400.0, 1e-12);
	const PolarLine found{402.0, 78 * 1.15 * kDeg, 501};
	EXPECT_TRUE(lines_match(found, truth, kRhoTolerancePx, kThetaTolerance));
	EXPECT_TRUE(lines_match(truth, found, kRhoTolerancePx, kThetaTolerance));
	EXPECT_FALSE(lines_match(found, {400.0, kPi / 2, 0}, kRhoTolerancePx, kThetaTolerance))
		<< "unanchored, ρ 400 at 90° is 2 px from ρ 402 at 89.7°";
	EXPECT_FALSE(lines_match({403.0, 78 * 1.15 * kDeg, 501}, truth, kRhoTolerancePx,
				 kThetaTolerance))
		<< "1.17 px off at the segment";
	/* Across the wrap: x = 200 from y = 0 to 479, anchored at (200, 239.5), seen at
	 * row 156 (179.4°): ρ = −200 cos 0.6° + 239.5 sin 0.6° = −199.989034 + 2.508017
	 * = −197.481017. */
	const PolarLine vertical = polar_line_of_segment(200, 0, 200, 479);
	EXPECT_TRUE(lines_match({-197.0, 156 * 1.15 * kDeg, 480}, vertical, kRhoTolerancePx,
				kThetaTolerance));
	EXPECT_FALSE(lines_match({-199.0, 156 * 1.15 * kDeg, 480}, vertical, kRhoTolerancePx,
				 kThetaTolerance));
}

TEST(CountLines, DetectedAndCorrect)
{
	const std::vector<PolarLine> truth = {{50.0, 0.0, 0}, {120.0, kPi / 2, 0}};
	const std::vector<PolarLine> found = {
		{50.4, 0.5 * kDeg, 130},  /* the first */
		{121.0, 90.0 * kDeg, 120}, /* the second, at the tolerance */
		{-49.6, 179.0 * kDeg, 110}, /* the first again across the wrap */
		{200.0, 30 * kDeg, 105},  /* no truth near */
	};
	const LineCounts c = count_lines(found, truth, kRhoTolerancePx, kThetaTolerance);
	EXPECT_EQ(c.detected, 4);
	EXPECT_EQ(c.correct, 3);
	EXPECT_EQ(count_lines({}, truth, kRhoTolerancePx, kThetaTolerance).detected, 0);
	EXPECT_EQ(count_lines(found, {}, kRhoTolerancePx, kThetaTolerance).correct, 0);
}

/* An edge map with a few straight lines one pixel wide. */
cv::Mat drawn_lines(int width, int height)
{
	cv::Mat edges(height, width, CV_8UC1, cv::Scalar(0));
	cv::line(edges, {40, 30}, {600, 60}, cv::Scalar(255), 1, cv::LINE_8);
	cv::line(edges, {320, 10}, {330, 470}, cv::Scalar(255), 1, cv::LINE_8);
	cv::line(edges, {20, 450}, {400, 200}, cv::Scalar(255), 1, cv::LINE_8);
	cv::line(edges, {100, 400}, {600, 400}, cv::Scalar(255), 1, cv::LINE_8);
	return edges;
}

struct CvLine {
	double rho_px, theta_rad;
	int votes;
};

/* cv::HoughLines with votes (CV_32FC3 output), votes > @p threshold, four-neighbour peaks. */
std::vector<CvLine> cv_hough(const cv::Mat &edges, int threshold)
{
	std::vector<cv::Vec3f> out; /* a fixed type: HoughLines then gives the votes */
	cv::HoughLines(edges, out, 1.0, 1.15 * kDeg, threshold);
	std::vector<CvLine> lines;
	for (const cv::Vec3f &v : out)
		lines.push_back({v[0], v[1], static_cast<int>(std::lround(v[2]))});
	return lines;
}

TEST(HoughLineDetector, AccumulatorHasOpenCvsVotes)
{
	const cv::Mat edges = drawn_lines(640, 480);
	HoughLineDetector detector;
	detector.lines_from_edges(edges);
	const cv::Mat &acc = detector.accumulator();
	/* N_θ = ⌊180 / 1.15⌋ + 1 = 157 (179.4° is 0.6° from 180°, more than Δθ/2 = 0.575°),
	 * N_ρ = 2 (640 + 480) + 1 = 2241. */
	ASSERT_EQ(acc.rows, 157);
	ASSERT_EQ(acc.cols, 2241);
	const std::vector<CvLine> cv_lines = cv_hough(edges, 20);
	ASSERT_GT(cv_lines.size(), 4u);
	for (const CvLine &l : cv_lines) {
		const int row = static_cast<int>(std::lround(l.theta_rad / (1.15 * kDeg)));
		const int col = static_cast<int>(std::lround(l.rho_px + (acc.cols - 1) / 2.0));
		ASSERT_GE(row, 0);
		ASSERT_LT(row, acc.rows);
		EXPECT_NEAR(detector.theta_of_row(row), l.theta_rad, 1e-5);
		EXPECT_NEAR(detector.rho_of_column(col), l.rho_px, 1e-4);
		EXPECT_EQ(acc.at<int>(row, col), l.votes) << "ρ " << l.rho_px << " θ " << l.theta_rad;
	}
}

TEST(HoughLineDetector, FiveByFivePeaksAreOpenCvPeaksWithoutStrongerNeighbours)
{
	const cv::Mat edges = drawn_lines(640, 480);
	HoughLineDetector detector;
	const std::vector<PolarLine> mine = detector.lines_from_edges(edges);
	const cv::Mat &acc = detector.accumulator();
	/* votes ≥ 100 is OpenCV's votes > 99. */
	const std::vector<CvLine> cv_lines = cv_hough(edges, 99);
	ASSERT_GE(mine.size(), 4u);
	ASSERT_GE(cv_lines.size(), mine.size()) << "4-neighbour peaks are a superset of 5×5 ones";
	for (std::size_t i = 1; i < mine.size(); i++)
		EXPECT_GE(mine[i - 1].votes, mine[i].votes) << "strongest first";
	for (const PolarLine &m : mine) {
		EXPECT_GE(m.votes, 100);
		const bool in_cv = std::any_of(cv_lines.begin(), cv_lines.end(), [&](const CvLine &l) {
			return std::fabs(l.rho_px - m.rho_px) < 1e-3 &&
			       std::fabs(l.theta_rad - m.theta_rad) < 1e-5 && l.votes == m.votes;
		});
		EXPECT_TRUE(in_cv) << "ρ " << m.rho_px << " θ " << m.theta_rad;
	}
	/* What OpenCV keeps and the 5×5 window drops has a cell at least as strong within ±2. */
	for (const CvLine &l : cv_lines) {
		const bool in_mine = std::any_of(mine.begin(), mine.end(), [&](const PolarLine &m) {
			return std::fabs(l.rho_px - m.rho_px) < 1e-3 &&
			       std::fabs(l.theta_rad - m.theta_rad) < 1e-5;
		});
		if (in_mine)
			continue;
		const int row = static_cast<int>(std::lround(l.theta_rad / (1.15 * kDeg)));
		const int col = static_cast<int>(std::lround(l.rho_px + (acc.cols - 1) / 2.0));
		int strongest = 0;
		for (int dn = -2; dn <= 2; dn++)
			for (int dr = -2; dr <= 2; dr++) {
				int n = row + dn, r = col + dr;
				if (r < 0 || r >= acc.cols)
					continue;
				if (n < 0 || n >= acc.rows) { /* wrapped, ρ mirrored */
					n = (n + acc.rows) % acc.rows;
					r = acc.cols - 1 - r;
				}
				if (n != row || r != col)
					strongest = std::max(strongest, acc.at<int>(n, r));
			}
		EXPECT_GE(strongest, l.votes) << "dropped a peak: ρ " << l.rho_px << " θ " << l.theta_rad;
	}
	/* The four drawn lines are among the peaks; the drawn segments are their ground truth. */
	const std::vector<PolarLine> truth = {
		polar_line_of_segment(40, 30, 600, 60),
		polar_line_of_segment(320, 10, 330, 470),
		polar_line_of_segment(20, 450, 400, 200),
		polar_line_of_segment(100, 400, 600, 400),
	};
	for (const PolarLine &t : truth)
		EXPECT_TRUE(std::any_of(mine.begin(), mine.end(), [&](const PolarLine &m) {
			return lines_match(m, t, kRhoTolerancePx, kThetaTolerance);
		})) << "drawn line ρ " << t.rho_px << " θ " << t.theta_rad << " not found";
}

TEST(HoughLineDetector, VerticalLineFoundOnceAcrossTheWrap)
{
	cv::Mat edges(480, 640, CV_8UC1, cv::Scalar(0));
	cv::line(edges, {200, 0}, {200, 479}, cv::Scalar(255));
	HoughLineDetector detector;
	const std::vector<PolarLine> lines = detector.lines_from_edges(edges);
	ASSERT_EQ(lines.size(), 1u);
	EXPECT_NEAR(lines[0].theta_rad, 0.0, 1e-9);
	EXPECT_NEAR(lines[0].rho_px, 200.0, 1e-9);
	EXPECT_EQ(lines[0].votes, 480);
}

/* A dark frame with a bright quadrilateral, corners in pixel-centre coordinates (pixel
 * (x, y) is lit when its centre is inside): its four sides are the ground truth. */
struct Frame {
	cv::Mat gray;
	std::vector<PolarLine> truth;
};

Frame quadrilateral(const std::vector<cv::Point2d> &corners_px)
{
	Frame f;
	f.gray = cv::Mat(480, 640, CV_8UC1, cv::Scalar(40));
	std::vector<cv::Point2f> poly(corners_px.begin(), corners_px.end());
	for (int y = 0; y < f.gray.rows; y++)
		for (int x = 0; x < f.gray.cols; x++)
			if (cv::pointPolygonTest(poly, cv::Point2f(static_cast<float>(x), static_cast<float>(y)), false) > 0)
				f.gray.at<std::uint8_t>(y, x) = 220;
	for (std::size_t i = 0; i < corners_px.size(); i++) {
		const cv::Point2d a = corners_px[i], b = corners_px[(i + 1) % corners_px.size()];
		f.truth.push_back(polar_line_of_segment(a.x, a.y, b.x, b.y));
	}
	return f;
}

TEST(HoughLineDetector, SharpRectangleAllFourSidesCorrect)
{
	const Frame f = quadrilateral({{99.5, 99.5}, {399.5, 99.5}, {399.5, 349.5}, {99.5, 349.5}});
	HoughLineDetector detector;
	const std::vector<PolarLine> lines = detector.detect(f.gray);
	const LineCounts c = count_lines(lines, f.truth, kRhoTolerancePx, kThetaTolerance);
	EXPECT_EQ(c.detected, 4);
	EXPECT_EQ(c.correct, 4);
}

TEST(HoughLineDetector, RotatedRectangleSidesCorrect)
{
	/* 360 × 260 px turned by 17° about (320, 240): no side on the θ grid. */
	std::vector<cv::Point2d> corners;
	const double cos17 = std::cos(17 * kDeg), sin17 = std::sin(17 * kDeg);
	for (const cv::Point2d &p : {cv::Point2d(-180, -130), cv::Point2d(180, -130),
				     cv::Point2d(180, 130), cv::Point2d(-180, 130)})
		corners.emplace_back(320 + cos17 * p.x - sin17 * p.y, 240 + sin17 * p.x + cos17 * p.y);
	const Frame f = quadrilateral(corners);
	HoughLineDetector detector;
	const std::vector<PolarLine> lines = detector.detect(f.gray);
	const LineCounts c = count_lines(lines, f.truth, kRhoTolerancePx, kThetaTolerance);
	EXPECT_GE(c.detected, 4);
	EXPECT_EQ(c.correct, 4) << c.detected << " lines found";
}

TEST(HoughLineDetector, WrongTruthOrDefocusCountsFewerCorrect)
{
	Frame f = quadrilateral({{99.5, 99.5}, {399.5, 99.5}, {399.5, 349.5}, {99.5, 349.5}});
	HoughLineDetector detector;
	/* Ground truth 3 px off in x and y: none of the lines is correct. */
	const std::vector<PolarLine> shifted =
		quadrilateral({{102.5, 102.5}, {402.5, 102.5}, {402.5, 352.5}, {102.5, 352.5}}).truth;
	EXPECT_EQ(count_lines(detector.detect(f.gray), f.truth, kRhoTolerancePx, kThetaTolerance)
			  .correct,
		  4);
	EXPECT_EQ(count_lines(detector.detect(f.gray), shifted, kRhoTolerancePx, kThetaTolerance)
			  .correct,
		  0);
	/* Defocused and dimmed: the gradient falls below Canny's high threshold of 200. */
	cv::Mat soft;
	cv::GaussianBlur(f.gray, soft, cv::Size(0, 0), 6.0);
	soft.convertTo(soft, CV_8U, 0.5, 20.0);
	EXPECT_EQ(count_lines(detector.detect(soft), f.truth, kRhoTolerancePx, kThetaTolerance).detected,
		  0);
}

TEST(HoughLineDetector, TimeAt640x480)
{
	/* The builtin room at the mean method's exposure (19 ms), a rectangle, and a
	 * texture with edges everywhere (the worst case: Hough's cost grows with edge pixels). */
	std::string error;
	sim::SimulatedCamera camera(sim::SceneSource::open("builtin:default", &error), 640, 480, 11);
	ExposureSettings s;
	s.exposure_us = 19000.0;
	s.focus = 0.5;
	const ImageView &room_view = camera.take(0, s);
	const cv::Mat room(480, 640, CV_8UC1, const_cast<std::uint8_t *>(room_view.data),
			   static_cast<std::size_t>(room_view.stride_bytes));
	cv::Mat textured(480, 640, CV_8UC1);
	cv::RNG rng(7);
	rng.fill(textured, cv::RNG::UNIFORM, 0, 256);
	cv::GaussianBlur(textured, textured, cv::Size(0, 0), 2.0);
	cv::normalize(textured, textured, 0, 255, cv::NORM_MINMAX);
	const Frame f = quadrilateral({{99.5, 99.5}, {399.5, 99.5}, {399.5, 349.5}, {99.5, 349.5}});
	HoughLineDetector detector;
	const std::pair<const char *, const cv::Mat *> images[] = {
		{"builtin room", &room}, {"rectangle", &f.gray}, {"textured", &textured}};
	for (const auto &[name, image] : images) {
		std::vector<double> ms;
		std::size_t found = 0;
		for (int i = 0; i < 21; i++) {
			const double t0 = sim::thread_cpu_us();
			found = detector.detect(*image).size();
			ms.push_back((sim::thread_cpu_us() - t0) / 1000.0);
		}
		std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
		cv::Mat edges;
		cv::Canny(*image, edges, 50, 200);
		std::printf("line measure 640x480 %s: median %.2f ms CPU over 21 (%d edge pixels, "
			    "%zu lines)\n",
			    name, ms[ms.size() / 2], cv::countNonZero(edges), found);
	}
}

} /* namespace */
