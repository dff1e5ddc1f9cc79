/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * Shim's gradient information: hand-computed values of paper 002 eq. 1–2 on
 * tiny images, the fast γ sweep against a straightforward OpenCV reference,
 * the shape of M(γ) on under- and over-exposed frames, per-cell sums, and
 * the per-call times of the whole metric pipeline (printed, not asserted).
 */
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "autoexposure/metrics/gradient_information.h"
#include "autoexposure/metrics/image_entropy.h"
#include "autoexposure/metrics/noise_estimate.h"
#include "autoexposure/metrics/reference_kernels.h"
#include "autoexposure/metrics/soft_percentile.h"
#include "autoexposure/metrics/working_image.h"

using namespace autoexposure;

namespace {

const std::vector<double> kAnchors = {0.1, 0.5, 0.8, 1.0, 1.2, 1.5, 1.9};

GradientInformationParams params(double delta, double lambda)
{
	GradientInformationParams p;
	p.delta = delta;
	p.lambda = lambda;
	return p;
}

/* The metric written out with OpenCV, one full pass per γ and a double log per pixel. */
double reference(const cv::Mat &luma01, double gamma, const GradientInformationParams &p)
{
	cv::Mat powered, gx, gy, magnitude;
	cv::pow(luma01, gamma, powered);
	cv::Sobel(powered, gx, CV_32F, 1, 0, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
	cv::Sobel(powered, gy, CV_32F, 0, 1, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
	cv::magnitude(gx, gy, magnitude);
	const double norm = std::log(p.lambda * (1.0 - p.delta) + 1.0);
	double sum = 0.0;
	for (int y = 0; y < magnitude.rows; y++)
		for (int x = 0; x < magnitude.cols; x++) {
			const double m = magnitude.at<float>(y, x) / (4.0 * std::sqrt(2.0));
			if (m >= p.delta)
				sum += std::log(p.lambda * (m - p.delta) + 1.0) / norm;
		}
	return sum / static_cast<double>(magnitude.total());
}

/* A scene-like 8-bit frame: blurred random blocks, a ramp and sensor noise. */
cv::Mat scene8(int width, int height, double gain, double offset, unsigned seed)
{
	cv::RNG rng(seed);
	cv::Mat blocks(height / 16, width / 16, CV_32F);
	rng.fill(blocks, cv::RNG::UNIFORM, 0.0, 1.0);
	cv::Mat scene;
	cv::resize(blocks, scene, cv::Size(width, height), 0, 0, cv::INTER_NEAREST);
	cv::GaussianBlur(scene, scene, cv::Size(0, 0), 1.5);
	for (int y = 0; y < height; y++)
		for (int x = 0; x < width; x++)
			scene.at<float>(y, x) = 0.7f * scene.at<float>(y, x) + 0.3f * x / width;
	cv::Mat noise(height, width, CV_32F);
	rng.fill(noise, cv::RNG::NORMAL, 0.0, 0.01);
	scene = scene * gain + offset + noise;
	cv::Mat out;
	scene.convertTo(out, CV_8U, 255.0);
	return out;
}

cv::Mat working(const cv::Mat &frame8, int target_width)
{
	WorkingImage w;
	EXPECT_TRUE(make_working_image(
		ImageView::gray8(frame8.data, frame8.cols, frame8.rows, frame8.step), target_width, &w));
	return w.luma;
}

/* Median of @p runs calls of @p f, in microseconds. */
template<typename F>
double median_us(int runs, F f)
{
	std::vector<double> t;
	for (int i = 0; i < runs; i++) {
		const auto start = std::chrono::steady_clock::now();
		f();
		t.push_back(std::chrono::duration<double, std::micro>(
				    std::chrono::steady_clock::now() - start)
				    .count());
	}
	std::nth_element(t.begin(), t.begin() + runs / 2, t.end());
	return t[runs / 2];
}

} /* namespace */

/*
 * 4×4, left half 0, right half 1. Columns 1 and 2 see g_x = (1 + 2 + 1) − 0
 * = 4, g_y = 0, so m = 4 / (4√2) = 0.707107; columns 0 and 3 see their
 * replicated neighbour, so m = 0. With δ 0.06, λ 1000:
 * m̄ = ln(1000 (0.707107 − 0.06) + 1) / ln(1000 · 0.94 + 1)
 *   = ln(648.107) / ln(941) = 6.474055 / 6.846943 = 0.945539,
 * M = 8 / 16 · 0.945539 = 0.472770.
 */
TEST(GradientInformation, StepEdgeByHand)
{
	cv::Mat img = cv::Mat::zeros(4, 4, CV_32F);
	img.colRange(2, 4).setTo(1.0f);
	EXPECT_NEAR(gradient_information(img, params(0.06, 1000.0)), 0.472770, 1e-5);

	/* δ 0.11, λ 10: ln(10 · 0.597107 + 1) / ln(10 · 0.89 + 1) = 1.941768 / 2.292535
	 * = 0.846996, M = 0.423498. */
	EXPECT_NEAR(gradient_information(img, params(0.11, 10.0)), 0.423498, 1e-5);

	/* The largest magnitude here is 0.707 < δ 0.8 (the thesis' value for
	 * another gradient scaling): nothing is information. */
	EXPECT_EQ(gradient_information(img, params(0.8, 1000.0)), 0.0);

	/* The same edge horizontally gives the same value. */
	EXPECT_NEAR(gradient_information(img.t(), params(0.06, 1000.0)), 0.472770, 1e-5);
}

/*
 * 3×3, a single 1 in the centre. Centre: g_x = g_y = 0. Edge pixels, e.g.
 * (0,1): g_x = (0 + 2·1 + 0) − 0 = 2, g_y = 0, m = 2 / (4√2) = 0.353553.
 * Corners, e.g. (0,0): g_x = 1 (only (1,1) in the right column), g_y = 1,
 * m = √2 / (4√2) = 0.25. With δ 0.06, λ 1000:
 * corners ln(191) / ln(941) = 0.767098, edges ln(294.553) / ln(941) = 0.830365,
 * M = (4 · 0.767098 + 4 · 0.830365) / 9 = 0.709983.
 */
TEST(GradientInformation, SinglePixelByHand)
{
	cv::Mat img = cv::Mat::zeros(3, 3, CV_32F);
	img.at<float>(1, 1) = 1.0f;
	EXPECT_NEAR(gradient_information(img, params(0.06, 1000.0)), 0.709983, 1e-5);

	/* δ 0.3: only the edge pixels count: ln(1000 · 0.053553 + 1) / ln(701)
	 * = 3.999180 / 6.552508 = 0.610328, M = 4 / 9 · 0.610328 = 0.271257. */
	EXPECT_NEAR(gradient_information(img, params(0.3, 1000.0)), 0.271257, 1e-5);
}

TEST(GradientInformation, FlatAndDegenerateImages)
{
	const GradientInformationParams p;
	EXPECT_EQ(gradient_information(cv::Mat(20, 30, CV_32F, cv::Scalar(0.4)), p), 0.0);
	EXPECT_EQ(gradient_information(cv::Mat(1, 1, CV_32F, cv::Scalar(1.0)), p), 0.0);
	EXPECT_EQ(gradient_information(cv::Mat(), p), 0.0);
	/* Parameters without a range (δ ≥ 1, λ ≤ 0) give 0, not NaN. */
	cv::Mat step = cv::Mat::zeros(4, 4, CV_32F);
	step.colRange(2, 4).setTo(1.0f);
	EXPECT_EQ(gradient_information(step, params(1.0, 1000.0)), 0.0);
	EXPECT_EQ(gradient_information(step, params(0.06, 0.0)), 0.0);
	EXPECT_EQ(gradient_information(step, params(0.06, -5.0)), 0.0);
	/* Only CV_32FC1 is read. */
	EXPECT_EQ(gradient_information(cv::Mat(4, 4, CV_8U, cv::Scalar(3)), p), 0.0);
	/* A black frame stays at 0 through every γ: 0^γ = 0. */
	for (double m : gradient_information_gamma(cv::Mat::zeros(20, 30, CV_32F), kAnchors, p))
		EXPECT_EQ(m, 0.0);
	/* γ outside (0, 100] is refused, the others still computed. */
	const std::vector<double> m = gradient_information_gamma(step, {0.0, -1.0, 1e9, 2.0}, p);
	ASSERT_EQ(m.size(), 4u);
	EXPECT_EQ(m[0], 0.0);
	EXPECT_EQ(m[1], 0.0);
	EXPECT_EQ(m[2], 0.0);
	/* 0 and 1 are fixed points of every power: the step edge's value. */
	EXPECT_NEAR(m[3], 0.472770, 1e-5);
}

/* A view into a larger image (row stride ≠ width) reads only its own pixels. */
TEST(GradientInformation, RoiView)
{
	cv::Mat big(10, 12, CV_32F, cv::Scalar(0.9));
	cv::Mat roi = big(cv::Rect(3, 2, 4, 4));
	roi.setTo(0.0f);
	roi.colRange(2, 4).setTo(1.0f);
	EXPECT_NEAR(gradient_information(roi, params(0.06, 1000.0)), 0.472770, 1e-5);
}

TEST(GradientInformation, MatchesReferenceAtEveryGamma)
{
	const GradientInformationParams p;
	const cv::Mat frame = scene8(1280, 800, 0.8, 0.1, 7);
	const cv::Mat luma = working(frame, 320);
	ASSERT_EQ(luma.cols, 320);
	ASSERT_EQ(luma.rows, 200);

	/* 16-bit input at 12 bits, not on the 8-bit grid. */
	cv::Mat frame16;
	frame.convertTo(frame16, CV_16U, 4095.0 / 255.0);
	cv::Mat noise(frame16.size(), CV_16S);
	cv::randu(noise, -8, 9);
	cv::add(frame16, noise, frame16, cv::noArray(), CV_16U);
	WorkingImage w16;
	ASSERT_TRUE(make_working_image(
		ImageView::gray16(frame16.data, frame16.cols, frame16.rows, frame16.step, 12), 320,
		&w16));

	double worst = 0.0;
	for (const cv::Mat *img : {&luma, static_cast<const cv::Mat *>(&w16.luma)}) {
		const std::vector<double> fast = gradient_information_gamma(*img, kAnchors, p);
		ASSERT_EQ(fast.size(), kAnchors.size());
		for (std::size_t i = 0; i < kAnchors.size(); i++) {
			const double ref = reference(*img, kAnchors[i], p);
			ASSERT_GT(ref, 1e-3) << "γ " << kAnchors[i];
			const double err = std::fabs(fast[i] - ref) / ref;
			worst = std::max(worst, err);
			EXPECT_LT(err, 1e-3) << "γ " << kAnchors[i] << ": " << fast[i] << " vs " << ref;
		}
		const double ref1 = reference(*img, 1.0, p);
		EXPECT_LT(std::fabs(gradient_information(*img, p) - ref1) / ref1, 1e-3);
	}
	std::printf("gradient_information_gamma: worst relative error vs reference %.2e\n", worst);
}

/*
 * The fast sums (one pass for all γ, m̄ mapped only in blocks of 8 with a
 * magnitude at δ or above) against the reference kernels (the whole log2
 * image, one pass per γ, every pixel mapped): the same values to the bit.
 * Full-resolution and working frames, widths that leave 0 to 7 pixels past
 * the last whole block, δ 0 (nothing left out), the default and a large δ
 * (most left out), a NaN pixel (its block is mapped, whatever that gives)
 * and γ out of range.
 */
TEST(GradientInformation, FastSumsMatchTheReference)
{
	const std::vector<double> gammas = {0.1, 0.5, 0.8, 1.0, 1.2, 1.5, 1.9, -1.0, 0.3};
	std::vector<cv::Mat> images;
	const cv::Mat frame = scene8(1280, 800, 0.8, 0.1, 11);
	images.push_back(working(frame, 0));
	images.push_back(working(frame, 320));
	for (int width = 57; width <= 64; width++)
		images.push_back(working(scene8(width, 48, 0.5, 0.2, width), 0));
	cv::Mat with_nan = images.back().clone();
	with_nan.at<float>(20, 30) = std::nanf("");
	for (const double delta : {0.0, 0.06, 0.3}) {
		const GradientInformationParams p = params(delta, 1000.0);
		for (const cv::Mat &img : images) {
			const std::vector<double> fast = gradient_information_gamma(img, gammas, p);
			const double fast_one = gradient_information(img, p);
			set_reference_kernels(true);
			const std::vector<double> ref = gradient_information_gamma(img, gammas, p);
			const double ref_one = gradient_information(img, p);
			set_reference_kernels(false);
			ASSERT_EQ(fast.size(), ref.size());
			for (std::size_t i = 0; i < gammas.size(); i++)
				EXPECT_EQ(fast[i], ref[i]) << img.size() << ", δ " << delta << ", γ " << gammas[i];
			EXPECT_EQ(fast_one, ref_one) << img.size() << ", δ " << delta;
			EXPECT_EQ(fast[7], 0.0);
			if (delta == 0.0)
				EXPECT_GT(fast[3], 0.0) << img.size();
		}
		const double nan_fast = gradient_information(with_nan, p);
		set_reference_kernels(true);
		const double nan_ref = gradient_information(with_nan, p);
		set_reference_kernels(false);
		EXPECT_EQ(std::memcmp(&nan_fast, &nan_ref, sizeof(double)), 0)
			<< nan_fast << " vs " << nan_ref << ", δ " << delta;
	}
	/* The full-resolution frame has whole blocks of 8 below the default δ
	 * (those left out) and blocks above it. */
	cv::Mat gx, gy, magnitude;
	cv::Sobel(images[0], gx, CV_32F, 1, 0, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
	cv::Sobel(images[0], gy, CV_32F, 0, 1, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
	cv::magnitude(gx, gy, magnitude);
	int below = 0, above = 0;
	for (int y = 0; y < magnitude.rows; y++)
		for (int x = 0; x + 8 <= magnitude.cols; x += 8) {
			double most = 0.0;
			for (int j = 0; j < 8; j++)
				most = std::max(most, static_cast<double>(magnitude.at<float>(y, x + j)));
			(most < 0.06 * 4.0 * std::sqrt(2.0) ? below : above)++;
		}
	EXPECT_GT(below, 0);
	EXPECT_GT(above, 0);
	std::printf("full resolution, δ 0.06: %d blocks of 8 left out, %d mapped\n", below, above);
}

/* Paper 002 Fig. 2: brightening (γ < 1) helps a dark frame, darkening a bright one. */
TEST(GradientInformation, GammaShapeFollowsExposure)
{
	const GradientInformationParams p;
	const cv::Mat dark = working(scene8(640, 400, 0.15, 0.0, 3), 320);
	const cv::Mat bright = working(scene8(640, 400, 0.15, 0.83, 3), 320);

	const std::vector<double> m_dark = gradient_information_gamma(dark, kAnchors, p);
	const std::vector<double> m_bright = gradient_information_gamma(bright, kAnchors, p);
	/* kAnchors[1] = 0.5, kAnchors[6] = 1.9. */
	EXPECT_GT(m_dark[1], m_dark[6]);
	EXPECT_GT(m_bright[6], m_bright[1]);
	/* And γ 1 is the plain metric. */
	EXPECT_NEAR(m_dark[3], gradient_information(dark, p), 1e-12);
}

TEST(GradientInformation, CellsAverageToTheWholeImage)
{
	const GradientInformationParams p;
	const cv::Mat luma = working(scene8(640, 400, 0.8, 0.1, 11), 320);
	const double whole = gradient_information(luma, p);

	/* 10 × 10 cells of 32 × 20 pixels: their mean is the whole-image mean. */
	const std::vector<double> cells = gradient_information_cells(luma, 10, 10, p);
	ASSERT_EQ(cells.size(), 100u);
	double mean = 0.0;
	for (double c : cells)
		mean += c / 100.0;
	EXPECT_NEAR(mean, whole, 1e-6);

	/* One cell is the whole image; uneven splits weigh cells by pixel count. */
	EXPECT_NEAR(gradient_information_cells(luma, 1, 1, p)[0], whole, 1e-9);
	const std::vector<double> uneven = gradient_information_cells(luma, 7, 3, p);
	double weighted = 0.0;
	for (int r = 0; r < 3; r++)
		for (int c = 0; c < 7; c++) {
			const int w = 320 * (c + 1) / 7 - 320 * c / 7;
			const int h = 200 * (r + 1) / 3 - 200 * r / 3;
			weighted += uneven[r * 7 + c] * w * h;
		}
	EXPECT_NEAR(weighted / (320.0 * 200.0), whole, 1e-6);

	EXPECT_TRUE(gradient_information_cells(luma, 0, 3, p).empty());
}

/* The step edge of StepEdgeByHand in the left cell, nothing in the right one. */
TEST(GradientInformation, CellsLocateTheEdge)
{
	cv::Mat img = cv::Mat::zeros(4, 8, CV_32F);
	img.colRange(2, 4).setTo(1.0f);
	img.colRange(4, 8).setTo(1.0f);
	const std::vector<double> cells = gradient_information_cells(img, 2, 1, params(0.06, 1000.0));
	ASSERT_EQ(cells.size(), 2u);
	EXPECT_NEAR(cells[0], 0.472770, 1e-5);
	EXPECT_EQ(cells[1], 0.0);
}

/* Per-call times on one core; printed for the report, never asserted. */
TEST(GradientInformation, PipelineTiming)
{
	const int runs = 41;
	const cv::Mat frame8 = scene8(1280, 800, 0.8, 0.1, 5);
	cv::Mat frame16;
	frame8.convertTo(frame16, CV_16U, 4095.0 / 255.0);
	const ImageView v8 = ImageView::gray8(frame8.data, 1280, 800, frame8.step);
	const ImageView v16 = ImageView::gray16(frame16.data, 1280, 800, frame16.step, 12);

	WorkingImage w;
	const double t8 = median_us(runs, [&] { make_working_image(v8, 320, &w); });
	const double t16 = median_us(runs, [&] { make_working_image(v16, 320, &w); });
	make_working_image(v8, 320, &w);

	const GradientInformationParams p;
	double sink = 0.0;
	const double t_one = median_us(runs, [&] { sink += gradient_information(w.luma, p); });
	const double t_gamma = median_us(runs, [&] {
		sink += gradient_information_gamma(w.luma, kAnchors, p)[0];
	});
	const double t_cells = median_us(runs, [&] {
		sink += gradient_information_cells(w.luma, 10, 10, p)[0];
	});
	const double t_entropy = median_us(runs, [&] { sink += image_entropy(w.luma); });
	const double t_noise = median_us(runs, [&] {
		sink += noise_estimate(w.luma, NoiseEstimateParams{});
	});

	cv::Mat gx, gy, magnitude;
	cv::Sobel(w.luma, gx, CV_32F, 1, 0, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
	cv::Sobel(w.luma, gy, CV_32F, 0, 1, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
	cv::magnitude(gx, gy, magnitude);
	const std::vector<float> values(magnitude.begin<float>(), magnitude.end<float>());
	const double t_perc = median_us(runs, [&] { sink += soft_percentile(values, 0.7, 5.0); });
	const double t_sort = median_us(runs, [&] { sink += soft_percentile(values, 0.7, 5.0, 0); });
	const double t_ref = median_us(5, [&] {
		for (double g : kAnchors)
			sink += reference(w.luma, g, p);
	});
	EXPECT_TRUE(std::isfinite(sink));

	std::printf("per call, median of %d, one core, 1280x800 -> 320x200:\n"
		    "  make_working_image GRAY8       %8.1f us\n"
		    "  make_working_image GRAY16 (12) %8.1f us\n"
		    "  gradient_information           %8.1f us\n"
		    "  gradient_information_gamma x7  %8.1f us (reference 7 passes %.1f us)\n"
		    "  gradient_information_cells 10x10 %6.1f us\n"
		    "  image_entropy                  %8.1f us\n"
		    "  noise_estimate                 %8.1f us\n"
		    "  soft_percentile 4096 bins      %8.1f us (exact sort %.1f us)\n",
		    runs, t8, t16, t_one, t_gamma, t_ref, t_cells, t_entropy, t_noise, t_perc, t_sort);
}
