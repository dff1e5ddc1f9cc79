/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * Image entropy (Shin 2019's L_ent before K_e): flat, uniform, hand-computed
 * two- and three-level histograms, the bin edges and the mask.
 */
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/core.hpp>

#include "autoexposure/metrics/image_entropy.h"
#include "autoexposure/metrics/reference_kernels.h"

using namespace autoexposure;

TEST(ImageEntropy, FlatImageIsZero)
{
	EXPECT_EQ(image_entropy(cv::Mat(20, 30, CV_32F, cv::Scalar(0.37))), 0.0);
	EXPECT_EQ(image_entropy(cv::Mat(20, 30, CV_32F, cv::Scalar(1.0))), 0.0);
	EXPECT_EQ(image_entropy(cv::Mat()), 0.0);
}

/* One pixel per bin: P(k) = 1/256 for all k, H = −256 · (1/256) log2(1/256) = 8. */
TEST(ImageEntropy, RampOverAllBinsIsLog2Bins)
{
	cv::Mat ramp(4, 64, CV_32F);
	for (int i = 0; i < 256; i++)
		ramp.at<float>(i / 64, i % 64) = (i + 0.5f) / 256.0f;
	EXPECT_NEAR(image_entropy(ramp), 8.0, 1e-12);
	/* The same pixels over 16 bins: 16 each, H = log2 16 = 4. */
	EXPECT_NEAR(image_entropy(ramp, 16), 4.0, 1e-12);

	/* An 8-bit frame's 256 codes k/255 land in 256 distinct bins (255/255 in the last). */
	cv::Mat codes(1, 256, CV_32F);
	for (int k = 0; k < 256; k++)
		codes.at<float>(0, k) = k / 255.0f;
	EXPECT_NEAR(image_entropy(codes), 8.0, 1e-12);
}

/*
 * 4 pixels: three at 0.1, one at 0.9. P = {3/4, 1/4}:
 * H = −(0.75 log2 0.75 + 0.25 log2 0.25) = 0.75 · 0.415037 + 0.25 · 2 = 0.811278.
 * Three levels in equal shares: log2 3 = 1.584963.
 */
TEST(ImageEntropy, HandComputedHistograms)
{
	cv::Mat img = (cv::Mat_<float>(2, 2) << 0.1f, 0.1f, 0.1f, 0.9f);
	EXPECT_NEAR(image_entropy(img), 0.811278, 1e-6);

	cv::Mat three = (cv::Mat_<float>(1, 6) << 0.0f, 0.0f, 0.5f, 0.5f, 1.0f, 1.0f);
	EXPECT_NEAR(image_entropy(three), 1.584963, 1e-6);
	/* Values in one bin are one level: 0.5 and 0.501 share bin 128 of 256. */
	cv::Mat same = (cv::Mat_<float>(1, 2) << 0.5f, 0.501f);
	EXPECT_EQ(image_entropy(same), 0.0);
	/* Out-of-range values go to the end bins. */
	cv::Mat outside = (cv::Mat_<float>(1, 4) << -0.2f, 0.0f, 1.0f, 1.5f);
	EXPECT_NEAR(image_entropy(outside), 1.0, 1e-12);
}

TEST(ImageEntropy, MaskLeavesPixelsOut)
{
	cv::Mat img = (cv::Mat_<float>(2, 2) << 0.1f, 0.1f, 0.1f, 0.9f);
	cv::Mat mask = (cv::Mat_<std::uint8_t>(2, 2) << 1, 1, 0, 255);
	/* Pixels 0.1, 0.1, 0.9: H = −(2/3 log2 2/3 + 1/3 log2 1/3) = 0.918296. */
	EXPECT_NEAR(image_entropy(img, 256, mask), 0.918296, 1e-6);

	cv::Mat only_dark = (cv::Mat_<std::uint8_t>(2, 2) << 1, 1, 1, 0);
	EXPECT_EQ(image_entropy(img, 256, only_dark), 0.0);
	EXPECT_EQ(image_entropy(img, 256, cv::Mat::zeros(2, 2, CV_8U)), 0.0);
	/* A mask of another size is refused rather than read out of bounds. */
	EXPECT_EQ(image_entropy(img, 256, cv::Mat::ones(3, 3, CV_8U)), 0.0);
}

/* The vectorised bins and interleaved histograms give the scalar loop's
 * entropy to the bit: odd widths, values below 0, above 1 and NaN. */
TEST(ImageEntropy, FastMatchesTheReference)
{
	cv::RNG rng(18);
	for (const cv::Size size : {cv::Size(1, 1), cv::Size(7, 3), cv::Size(250, 160), cv::Size(333, 211)}) {
		cv::Mat img(size, CV_32FC1);
		rng.fill(img, cv::RNG::UNIFORM, -0.1, 1.1);
		img.at<float>(0, 0) = std::nanf("");
		for (int bins : {1, 7, 256, 4096}) {
			const double fast = autoexposure::image_entropy(img, bins);
			autoexposure::set_reference_kernels(true);
			const double reference = autoexposure::image_entropy(img, bins);
			autoexposure::set_reference_kernels(false);
			EXPECT_EQ(fast, reference) << size << ", " << bins << " bins";
		}
	}
}
