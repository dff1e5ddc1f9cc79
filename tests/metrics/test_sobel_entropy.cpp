/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * Entropy of Sobel gradient (Nguyen & Jeon eq. 1–3) and the Bhattacharyya
 * coefficient (eq. 7): hand-computed step edges, flat images, contrast and
 * blur, 8- against 16-bit frames; the one-pass histogram against the
 * cv::Sobel + cv::magnitude one it replaced, kept here as the reference.
 */
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "autoexposure/image_view.h"
#include "autoexposure/metrics/sobel_entropy.h"
#include "autoexposure/metrics/working_image.h"
#include "autoexposure/sim/frame_renderer.h"
#include "autoexposure/sim/procedural_room_scene.h"

using namespace autoexposure;

namespace {

/* Columns 0..3 at @p low, 4..7 at @p high, 10 rows. */
cv::Mat step_edge(float low, float high)
{
	cv::Mat m(10, 8, CV_32F, cv::Scalar(low));
	m.colRange(4, 8).setTo(high);
	return m;
}

cv::Mat texture(double contrast, std::uint32_t seed)
{
	std::mt19937 rng(seed);
	std::uniform_real_distribution<float> u(-1.0f, 1.0f);
	cv::Mat m(120, 160, CV_32F);
	for (int y = 0; y < m.rows; y++)
		for (int x = 0; x < m.cols; x++)
			m.at<float>(y, x) = 0.5f + static_cast<float>(contrast) * 0.5f * u(rng);
	return m;
}

/*
 * The reference: the histogram as it was computed before the one-pass
 * version, two cv::Sobel passes into image-sized buffers, cv::magnitude and
 * the binning. Also returns, in @p near_edge, the pixels whose scaled
 * magnitude lies within a relative 1e-6 (8 float ulps) of a bin edge: the
 * only ones a different float rounding of the same sums can move.
 */
std::vector<std::uint64_t> reference_counts(const cv::Mat &luma01, int bins, double full_scale,
					    std::uint64_t *near_edge)
{
	cv::Mat gx, gy, mag;
	cv::Sobel(luma01, gx, CV_32F, 1, 0, 3);
	cv::Sobel(luma01, gy, CV_32F, 0, 1, 3);
	cv::magnitude(gx, gy, mag);
	std::vector<std::uint64_t> counts(static_cast<std::size_t>(bins), 0);
	const float scale = static_cast<float>(bins / full_scale);
	const float last = static_cast<float>(bins - 1);
	*near_edge = 0;
	for (int y = 0; y < mag.rows; y++)
		for (int x = 0; x < mag.cols; x++) {
			const float v = mag.at<float>(y, x) * scale;
			counts[static_cast<std::size_t>(v > 0.0f ? std::min(v, last) : 0.0f)]++;
			const float edge = std::round(v);
			if (edge >= 1.0f && edge <= last && std::fabs(v - edge) <= 1e-6f * edge)
				(*near_edge)++;
		}
	return counts;
}

/*
 * Pixel·bins between the two histograms of @p luma01 (the earth mover's
 * distance Σ_k |C_ref(k) − C(k)| of the cumulative counts): 0 when they are
 * the same, 1 per pixel moved to a neighbouring bin. Expects it not to exceed
 * the reference's pixels at a bin edge, and returns it.
 */
std::uint64_t compare_to_reference(const cv::Mat &luma01, int bins = 256,
				   double full_scale = kSobelMagnitudeBound)
{
	std::uint64_t near_edge = 0;
	const std::vector<std::uint64_t> ref = reference_counts(luma01, bins, full_scale, &near_edge);
	const std::vector<double> h = sobel_gradient_histogram(luma01, bins, full_scale);
	EXPECT_EQ(h.size(), ref.size());
	if (h.size() != ref.size())
		return 0;
	const double n = static_cast<double>(luma01.total());
	std::int64_t cum_ref = 0, cum = 0;
	std::uint64_t moved = 0;
	for (std::size_t k = 0; k < h.size(); k++) {
		cum_ref += static_cast<std::int64_t>(ref[k]);
		cum += std::llround(h[k] * n);
		moved += static_cast<std::uint64_t>(std::llabs(cum_ref - cum));
	}
	EXPECT_EQ(cum, cum_ref) << "the histogram does not count every pixel once";
	EXPECT_LE(moved, near_edge) << luma01.cols << "×" << luma01.rows << ", " << bins
				    << " bins: pixels moved further than float rounding can";
	return moved;
}

cv::Mat uniform_noise(int width, int height, std::uint32_t seed)
{
	cv::Mat m(height, width, CV_32F);
	std::mt19937 rng(seed);
	std::uniform_real_distribution<float> u(0.0f, 1.0f);
	for (int y = 0; y < height; y++)
		for (int x = 0; x < width; x++)
			m.at<float>(y, x) = u(rng);
	return m;
}

} /* namespace */

TEST(SobelEntropy, FlatImageIsZero)
{
	const cv::Mat flat(12, 16, CV_32F, cv::Scalar(0.6));
	EXPECT_EQ(sobel_gradient_entropy(flat), 0.0);
	const std::vector<double> h = sobel_gradient_histogram(flat);
	ASSERT_EQ(h.size(), 256u);
	EXPECT_EQ(h[0], 1.0);
}

/*
 * A 0 → 1 step between columns 3 and 4: the x kernel [−1 0 1; −2 0 2; −1 0 1]
 * gives (1 + 2 + 1) · (1 − 0) = 4 at columns 3 and 4 of every row (the
 * rows are equal, so the reflected border rows too), 0 elsewhere (column 0
 * and 7 reflect onto equal neighbours). Magnitude 4 is bin
 * floor(4 · 256 / 4√2) = floor(181.02) = 181 and holds 2/8 of the pixels:
 * h = −(¼ log2 ¼ + ¾ log2 ¾) = 0.811278 bits.
 */
TEST(SobelEntropy, StepEdgeHandComputed)
{
	const std::vector<double> h = sobel_gradient_histogram(step_edge(0.0f, 1.0f));
	ASSERT_EQ(h.size(), 256u);
	EXPECT_DOUBLE_EQ(h[0], 0.75);
	EXPECT_DOUBLE_EQ(h[181], 0.25);
	EXPECT_NEAR(sobel_gradient_entropy(step_edge(0.0f, 1.0f)), 0.8112781244591328, 1e-12);
	/* Half the step: magnitude 2, bin floor(90.51) = 90; same entropy. */
	const std::vector<double> half = sobel_gradient_histogram(step_edge(0.25f, 0.75f));
	EXPECT_DOUBLE_EQ(half[90], 0.25);
	/* 16 bins of 4√2/16 = 0.354: magnitude 4 in bin floor(11.31) = 11. */
	const std::vector<double> coarse = sobel_gradient_histogram(step_edge(0.0f, 1.0f), 16);
	ASSERT_EQ(coarse.size(), 16u);
	EXPECT_DOUBLE_EQ(coarse[11], 0.25);
	/* A full scale of 2 clips magnitude 4 into the last bin. */
	const std::vector<double> clipped = sobel_gradient_histogram(step_edge(0.0f, 1.0f), 8, 2.0);
	EXPECT_DOUBLE_EQ(clipped[7], 0.25);
}

/* Eq. 2 on a histogram: ½, ¼, ¼ gives ½·1 + ¼·2 + ¼·2 = 1.5 bits. */
TEST(SobelEntropy, HistogramEntropyHandComputed)
{
	EXPECT_DOUBLE_EQ(histogram_entropy({0.5, 0.25, 0.25, 0.0}), 1.5);
	EXPECT_DOUBLE_EQ(histogram_entropy({1.0}), 0.0);
	EXPECT_DOUBLE_EQ(histogram_entropy({}), 0.0);
}

TEST(SobelEntropy, MoreContrastAndSharperMeanMore)
{
	const cv::Mat low = texture(0.05, 7), high = texture(0.4, 7);
	EXPECT_GT(sobel_gradient_entropy(high), sobel_gradient_entropy(low) + 1.0);
	cv::Mat blurred;
	cv::GaussianBlur(high, blurred, cv::Size(0, 0), 2.0);
	EXPECT_GT(sobel_gradient_entropy(high), sobel_gradient_entropy(blurred) + 0.5);
}

/* The same scene as GRAY8 and as 12-bit GRAY16: the working image scales both to 0..1. */
TEST(SobelEntropy, EightAndSixteenBitAgree)
{
	const cv::Mat t = texture(0.6, 3);
	cv::Mat g8(t.size(), CV_8U), g16(t.size(), CV_16U);
	t.convertTo(g8, CV_8U, 255.0);
	t.convertTo(g16, CV_16U, 4095.0);
	WorkingImage w8, w16;
	ASSERT_TRUE(make_working_image(ImageView::gray8(g8.data, g8.cols, g8.rows, g8.step), 0, &w8));
	ASSERT_TRUE(make_working_image(
		ImageView::gray16(g16.data, g16.cols, g16.rows, g16.step, 12), 0, &w16));
	const double h8 = sobel_gradient_entropy(w8.luma), h16 = sobel_gradient_entropy(w16.luma);
	EXPECT_GT(h8, 4.0);
	EXPECT_NEAR(h8, h16, 0.05);
}

TEST(SobelEntropy, BadInputGivesEmpty)
{
	EXPECT_TRUE(sobel_gradient_histogram(cv::Mat()).empty());
	EXPECT_TRUE(sobel_gradient_histogram(cv::Mat(4, 4, CV_8U, cv::Scalar(3))).empty());
	EXPECT_TRUE(sobel_gradient_histogram(cv::Mat(4, 4, CV_32F, cv::Scalar(0.5)), 0).empty());
	EXPECT_TRUE(sobel_gradient_histogram(cv::Mat(4, 4, CV_32F, cv::Scalar(0.5)), 8, 0.0).empty());
	EXPECT_EQ(sobel_gradient_entropy(cv::Mat()), 0.0);
}

/* Eq. 7: identical histograms give 1, disjoint 0, (½, ½) against (1, 0) √½. */
TEST(Bhattacharyya, HandComputed)
{
	const std::vector<double> p{0.2, 0.3, 0.5};
	EXPECT_NEAR(bhattacharyya_coefficient(p, p), 1.0, 1e-15);
	EXPECT_EQ(bhattacharyya_coefficient({1.0, 0.0}, {0.0, 1.0}), 0.0);
	EXPECT_NEAR(bhattacharyya_coefficient({0.5, 0.5}, {1.0, 0.0}), 0.7071067811865476, 1e-15);
	EXPECT_EQ(bhattacharyya_coefficient({1.0}, {0.5, 0.5}), 0.0);
	EXPECT_EQ(bhattacharyya_coefficient({}, {}), 0.0);
	/* A real frame's histogram against itself. */
	const std::vector<double> h = sobel_gradient_histogram(texture(0.3, 5));
	EXPECT_NEAR(bhattacharyya_coefficient(h, h), 1.0, 1e-12);
}

/*
 * The one-pass histogram against the reference on random images of odd and
 * degenerate sizes (the reflected borders: 1 and 2 rows or columns), other
 * bin counts and a clipping full scale. Moved pixel·bins are printed: 0 when
 * the float sums are the reference's to the bit.
 */
TEST(SobelEntropyReference, RandomImages)
{
	struct Size {
		int width, height;
	};
	std::uint64_t moved = 0, pixels = 0;
	std::uint32_t seed = 1;
	for (const Size sz : {Size{320, 240}, Size{317, 13}, Size{1, 9}, Size{9, 1}, Size{2, 2},
			      Size{1, 1}, Size{33, 2}, Size{7, 65}}) {
		const cv::Mat m = uniform_noise(sz.width, sz.height, seed++);
		moved += compare_to_reference(m);
		moved += compare_to_reference(m, 16);
		moved += compare_to_reference(m, 4096);
		moved += compare_to_reference(m, 64, 2.0);
		pixels += 4 * m.total();
	}
	std::printf("random images: %llu pixel·bins moved of %llu pixels\n",
		    static_cast<unsigned long long>(moved), static_cast<unsigned long long>(pixels));
}

/* 8-bit and 12- and 16-bit frames through the working image, as the grid methods measure them. */
TEST(SobelEntropyReference, EightAndSixteenBitWorkingImages)
{
	std::mt19937 rng(11);
	std::uint64_t moved = 0;
	for (int bit_depth : {8, 12, 16}) {
		const unsigned max = (1u << bit_depth) - 1u;
		std::uniform_int_distribution<unsigned> d(0, max);
		cv::Mat frame(480, 640, bit_depth == 8 ? CV_8U : CV_16U);
		for (int y = 0; y < frame.rows; y++)
			for (int x = 0; x < frame.cols; x++) {
				/* Smooth ramps with noise on them: flat and busy regions both. */
				const unsigned ramp = static_cast<unsigned>(max * (x / 640.0));
				const unsigned v = (x / 80) % 2 ? ramp : std::min(max, ramp / 2 + d(rng) / 8);
				if (bit_depth == 8)
					frame.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(v);
				else
					frame.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(v);
			}
		const ImageView view =
			bit_depth == 8
				? ImageView::gray8(frame.data, frame.cols, frame.rows, frame.step)
				: ImageView::gray16(frame.data, frame.cols, frame.rows, frame.step,
						    bit_depth);
		for (int width : {320, 0}) {
			WorkingImage w;
			ASSERT_TRUE(make_working_image(view, width, &w));
			moved += compare_to_reference(w.luma);
		}
	}
	std::printf("8/12/16-bit frames: %llu pixel·bins moved\n",
		    static_cast<unsigned long long>(moved));
}

/* The simulated room at exposures and focus settings across the grid, 8- and 12-bit. */
TEST(SobelEntropyReference, SimulatedRoom)
{
	std::uint64_t moved = 0;
	for (const sim::OutputFormat format : {sim::OutputFormat::Gray8, sim::OutputFormat::Gray16}) {
		sim::FrameRenderer r(std::make_shared<sim::ProceduralRoomScene>());
		r.set_format({format, 640, 480});
		sim::SensorParameters p;
		p.bit_depth = format == sim::OutputFormat::Gray16 ? 12 : 8;
		r.set_sensor(p);
		const std::ptrdiff_t stride = static_cast<std::ptrdiff_t>(r.row_bytes());
		std::vector<std::uint8_t> data(static_cast<std::size_t>(stride) * 480);
		std::uint64_t index = 0;
		for (double exposure_us : {50.0, 2000.0, 30000.0})
			for (double focus : {0.0, 0.5, 1.0}) {
				sim::FrameRequest req;
				req.index = index++;
				req.settings.exposure_us = exposure_us;
				req.settings.focus = focus;
				r.render(req, data.data(), stride);
				const ImageView view =
					format == sim::OutputFormat::Gray16
						? ImageView::gray16(data.data(), 640, 480, stride,
								    p.bit_depth)
						: ImageView::gray8(data.data(), 640, 480, stride);
				WorkingImage w;
				ASSERT_TRUE(make_working_image(view, 320, &w));
				moved += compare_to_reference(w.luma);
			}
	}
	std::printf("simulated room: %llu pixel·bins moved\n", static_cast<unsigned long long>(moved));
}
