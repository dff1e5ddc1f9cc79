/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "autoexposure/sim/gaussian_noise.h"

using autoexposure::sim::GaussianNoise;

TEST(GaussianNoise, StandardNormalMoments)
{
	const GaussianNoise noise(0, 0);
	const int n = 1 << 20;
	double sum = 0.0, sum_sq = 0.0, sum_4 = 0.0, lag1 = 0.0;
	float prev = noise(0);
	for (int i = 0; i < n; i++) {
		const double z = noise(i);
		sum += z;
		sum_sq += z * z;
		sum_4 += z * z * z * z;
		if (i)
			lag1 += z * prev;
		prev = static_cast<float>(z);
	}
	EXPECT_NEAR(sum / n, 0.0, 0.005);
	EXPECT_NEAR(sum_sq / n, 1.0, 0.005);
	EXPECT_NEAR(sum_4 / n, 3.0, 0.05); /* kurtosis of a normal */
	EXPECT_NEAR(lag1 / n, 0.0, 0.005);
}

TEST(GaussianNoise, SameSeedAndFrameSameSamples)
{
	const GaussianNoise a(42, 9), b(42, 9), c(42, 10), d(43, 9);
	int same_c = 0, same_d = 0;
	for (int i = 0; i < 10000; i++) {
		ASSERT_EQ(a(i), b(i));
		same_c += a(i) == c(i);
		same_d += a(i) == d(i);
	}
	/* Unrelated streams agree only by chance (1 in 2^14 per sample). */
	EXPECT_LT(same_c, 10);
	EXPECT_LT(same_d, 10);
}

TEST(GaussianNoise, FramesAreUncorrelated)
{
	const GaussianNoise a(1, 0), b(1, 1);
	double sum = 0.0;
	const int n = 1 << 18;
	for (int i = 0; i < n; i++)
		sum += double(a(i)) * b(i);
	EXPECT_NEAR(sum / n, 0.0, 0.01);
}
