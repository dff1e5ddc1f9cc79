/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * Immerkær's noise estimate (Shin 2019, thesis eq. 3.23–3.25): the formula by
 * hand on a tiny image, recovery of synthetic Gaussian σ on flat and shaded
 * images, and the homogeneous/unsaturated masks.
 */
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/core.hpp>

#include "autoexposure/metrics/noise_estimate.h"

using namespace autoexposure;

namespace {

/* @p base plus N(0, σ²) noise; no clipping at the levels used here. */
cv::Mat with_noise(const cv::Mat &base, double sigma, unsigned seed)
{
	cv::Mat noise(base.size(), CV_32F);
	cv::RNG rng(seed);
	rng.fill(noise, cv::RNG::NORMAL, 0.0, sigma);
	return base + noise;
}

cv::Mat flat(double level)
{
	return cv::Mat(200, 320, CV_32F, cv::Scalar(level));
}

/* A gentle shading: 0.3 at the left to 0.7 at the right, plus a vertical tilt. */
cv::Mat ramp()
{
	cv::Mat img(200, 320, CV_32F);
	for (int y = 0; y < img.rows; y++)
		for (int x = 0; x < img.cols; x++)
			img.at<float>(y, x) = 0.3f + 0.4f * x / img.cols + 0.1f * y / img.rows;
	return img;
}

} /* namespace */

/*
 * 3×3, one interior pixel. With I = 0.5 everywhere except the centre 0.5 + a:
 * I ∗ M at the centre = 4a, the Sobel magnitude is 0 (the only pixel, so it is
 * its own p-th percentile), N_S = 1:
 * σ = √(π/2) · |4a| / 6 = 1.253314 · 4 · 0.03 / 6 = 0.025066 for a = 0.03.
 */
TEST(NoiseEstimate, SinglePixelByHand)
{
	cv::Mat img(3, 3, CV_32F, cv::Scalar(0.5));
	img.at<float>(1, 1) = 0.53f;
	EXPECT_NEAR(noise_estimate(img, NoiseEstimateParams{}), 0.025066, 1e-5);

	/* An edge pixel at the corner, (0,0) = 0.5 + 0.03: M's corner weight is 1,
	 * so σ = 1.253314 · 0.03 / 6 = 0.0062666. */
	cv::Mat corner(3, 3, CV_32F, cv::Scalar(0.5));
	corner.at<float>(0, 0) = 0.53f;
	EXPECT_NEAR(noise_estimate(corner, NoiseEstimateParams{}), 0.0062666, 1e-6);
}

TEST(NoiseEstimate, RecoversGaussianSigmaOnFlatAndRamp)
{
	const NoiseEstimateParams p;
	for (double sigma : {0.01, 0.02}) {
		const double on_flat = noise_estimate(with_noise(flat(0.5), sigma, 1), p);
		const double on_ramp = noise_estimate(with_noise(ramp(), sigma, 2), p);
		EXPECT_NEAR(on_flat, sigma, 0.1 * sigma) << "flat, σ " << sigma;
		EXPECT_NEAR(on_ramp, sigma, 0.1 * sigma) << "ramp, σ " << sigma;
	}
	/* Twice the noise reads as (close to) twice the σ. */
	const double s1 = noise_estimate(with_noise(flat(0.5), 0.01, 3), p);
	const double s2 = noise_estimate(with_noise(flat(0.5), 0.02, 3), p);
	EXPECT_NEAR(s2 / s1, 2.0, 0.05);
	/* A clean image has none. */
	EXPECT_NEAR(noise_estimate(ramp(), p), 0.0, 1e-6);
}

TEST(NoiseEstimate, FullySaturatedOrTinyImagesGiveZero)
{
	const NoiseEstimateParams p;
	EXPECT_EQ(noise_estimate(flat(1.0), p), 0.0);
	EXPECT_EQ(noise_estimate(flat(0.0), p), 0.0);
	/* Noise on a clipped frame is out of [τ_l, τ_h] everywhere. */
	EXPECT_EQ(noise_estimate(with_noise(flat(0.99), 0.01, 4), p), 0.0);
	EXPECT_EQ(noise_estimate(cv::Mat(2, 5, CV_32F, cv::Scalar(0.5)), p), 0.0);
	EXPECT_EQ(noise_estimate(cv::Mat(), p), 0.0);
}

/*
 * Left half clipped white, right half mid-grey with σ 0.02 noise. Only the
 * right half is measured; with the percentile taken over all pixels the
 * clipped half's zero gradients would set the threshold to 0 and return 0.
 */
TEST(NoiseEstimate, IgnoresClippedPixels)
{
	cv::Mat img = with_noise(flat(0.5), 0.02, 5);
	img.colRange(0, 160).setTo(1.0f);
	const double sigma = noise_estimate(img, NoiseEstimateParams{});
	EXPECT_NEAR(sigma, 0.02, 0.002);

	/* Dark pixels below τ_l are left out alike. */
	cv::Mat dark = with_noise(flat(0.5), 0.02, 6);
	dark.colRange(0, 160).setTo(0.01f);
	EXPECT_NEAR(noise_estimate(dark, NoiseEstimateParams{}), 0.02, 0.002);
}

/*
 * Strong texture (a fine checkerboard) would swamp |I ∗ M|; the homogeneous
 * mask keeps it out as long as flat pixels make up more than p of the frame.
 */
TEST(NoiseEstimate, HomogeneousMaskSkipsTexture)
{
	cv::Mat img = flat(0.5);
	for (int y = 0; y < img.rows; y++)
		for (int x = 0; x < 100; x++)
			img.at<float>(y, x) = ((x / 2 + y / 2) % 2) ? 0.8f : 0.2f;
	img = with_noise(img, 0.01, 7);
	NoiseEstimateParams p;
	EXPECT_NEAR(noise_estimate(img, p), 0.01, 0.001);

	/* With every pixel counted as homogeneous the texture dominates. */
	p.homogeneous_percentile = 1.0;
	EXPECT_GT(noise_estimate(img, p), 0.05);
}
