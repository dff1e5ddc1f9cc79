/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * Entropy of Sobel gradient (Nguyen & Jeon eq. 1–3) and the Bhattacharyya
 * coefficient (eq. 7): hand-computed step edges, flat images, contrast and
 * blur, 8- against 16-bit frames.
 */
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "autoexposure/image_view.h"
#include "autoexposure/metrics/sobel_entropy.h"
#include "autoexposure/metrics/working_image.h"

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
