/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * Zhang 2017's soft percentile (thesis eq. 3.9–3.10): the weights by hand,
 * their edge cases (p S < 1, p = 1, S = 1), the histogram ranking against
 * the exact sort, monotonicity in p and the per-value weights.
 */
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include <opencv2/core.hpp>

#include "autoexposure/metrics/reference_kernels.h"
#include "autoexposure/metrics/soft_percentile.h"

using namespace autoexposure;

namespace {

double sum(const std::vector<double> &w)
{
	return std::accumulate(w.begin(), w.end(), 0.0);
}

/*
 * 64k gradient-like magnitudes: a third exactly 0 (flat areas), the rest
 * exponential with a long tail, as a Sobel of a natural frame looks.
 */
std::vector<float> gradient_values(unsigned seed)
{
	cv::RNG rng(seed);
	std::vector<float> v(65536);
	for (float &x : v) {
		const bool flat = rng.uniform(0.0, 1.0) < 0.33;
		x = flat ? 0.0f : static_cast<float>(-0.05 * std::log(1.0 - rng.uniform(0.0, 1.0)));
	}
	return v;
}

} /* namespace */

/*
 * S = 4, p = 0.5, k = 1, so pS = 2:
 *   i = 1 ≤ 2: sin(π·1 / (2·2)) = sin(π/4) = 0.707107
 *   i = 2 ≤ 2: sin(π·2 / 4) = 1
 *   i = 3 > 2: sin(π/2 − π(3 − 2) / (2(4 − 2))) = sin(π/4) = 0.707107
 *   i = 4 > 2: sin(π/2 − π·2 / 4) = sin 0 = 0
 * N = 2.414214, W = {0.292893, 0.414214, 0.292893, 0}. With k = 2 the
 * squares {0.5, 1, 0.5, 0} / 2 = {0.25, 0.5, 0.25, 0}.
 */
TEST(SoftPercentile, WeightsByHand)
{
	const std::vector<double> w = soft_percentile_weights(4, 0.5, 1.0);
	ASSERT_EQ(w.size(), 4u);
	EXPECT_NEAR(w[0], 0.292893, 1e-6);
	EXPECT_NEAR(w[1], 0.414214, 1e-6);
	EXPECT_NEAR(w[2], 0.292893, 1e-6);
	EXPECT_NEAR(w[3], 0.0, 1e-12);
	EXPECT_NEAR(sum(w), 1.0, 1e-12);

	const std::vector<double> w2 = soft_percentile_weights(4, 0.5, 2.0);
	EXPECT_NEAR(w2[0], 0.25, 1e-12);
	EXPECT_NEAR(w2[1], 0.5, 1e-12);
	EXPECT_NEAR(w2[2], 0.25, 1e-12);

	/*
	 * S = 5, p = 0.3, k = 1, pS = 1.5: sin(π/3) = 0.866025, then
	 * cos(π·0.5/7) = 0.974928, cos(π·1.5/7) = 0.781831, cos(π·2.5/7) = 0.433884,
	 * 0; N = 3.056669 → {0.283323, 0.318951, 0.255779, 0.141947, 0}.
	 */
	const std::vector<double> w5 = soft_percentile_weights(5, 0.3, 1.0);
	const double expected[] = {0.283323, 0.318951, 0.255779, 0.141947, 0.0};
	for (int i = 0; i < 5; i++)
		EXPECT_NEAR(w5[i], expected[i], 1e-6) << "i " << i + 1;
}

/* Values {0, 1, 5, 10} in any order, p 0.5, k 1: 0.414214 · 1 + 0.292893 · 5 = 1.878680. */
TEST(SoftPercentile, ValueByHand)
{
	const std::vector<float> values = {5.0f, 0.0f, 10.0f, 1.0f};
	EXPECT_NEAR(soft_percentile(values, 0.5, 1.0, 0), 1.878680, 1e-6);
	/* 4 distinct values in 4096 bins: one per bin, the same ranks. */
	EXPECT_NEAR(soft_percentile(values, 0.5, 1.0), 1.878680, 1e-6);
	EXPECT_EQ(soft_percentile({}, 0.5, 1.0), 0.0);
	EXPECT_EQ(soft_percentile(std::vector<float>(100, 0.0f), 0.5, 1.0), 0.0);
}

TEST(SoftPercentile, EdgeCasesStayFinite)
{
	/* The thesis' p = 0.00001: pS = 0.64 < 1, only the falling branch. */
	for (double p : {0.00001, 0.0, 1.0, 0.999999, 1.5, -0.1}) {
		for (int count : {1, 2, 3, 64000}) {
			const std::vector<double> w = soft_percentile_weights(count, p, 7.0);
			ASSERT_EQ(w.size(), static_cast<std::size_t>(count));
			for (double v : w)
				ASSERT_TRUE(std::isfinite(v) && v >= 0.0) << "p " << p << " S " << count;
			EXPECT_NEAR(sum(w), 1.0, 1e-9) << "p " << p << " S " << count;
		}
	}
	/* pS < 1: the lowest rank weighs most; p = 1: the highest. */
	const std::vector<double> low = soft_percentile_weights(1000, 0.00001, 7.0);
	EXPECT_GT(low.front(), low[1]);
	EXPECT_EQ(low.back(), 0.0);
	const std::vector<double> high = soft_percentile_weights(1000, 1.0, 7.0);
	EXPECT_GT(high.back(), high[998]);
	EXPECT_NEAR(high.front(), 0.0, 1e-12);
	/* S = 1: the one value is the percentile. */
	EXPECT_EQ(soft_percentile_weights(1, 0.5, 5.0), std::vector<double>{1.0});
	EXPECT_TRUE(soft_percentile_weights(0, 0.5, 5.0).empty());

	const std::vector<float> g = gradient_values(1);
	EXPECT_TRUE(std::isfinite(soft_percentile(g, 0.00001, 7.0)));
	EXPECT_TRUE(std::isfinite(soft_percentile(g, 1.0, 7.0)));
}

/*
 * Values so small that bins / max overflows a float (found by
 * fuzz_soft_percentile: corpus/soft_percentile/regress-tiny-values): the
 * bin index was inf or NaN cast to int, a histogram write out of bounds.
 */
TEST(SoftPercentile, TinyValuesStayInTheHistogram)
{
	const std::vector<float> tiny = {1e-40f, 0.0f, 5e-41f, 1e-45f, 2e-39f, 0.0f, 1e-38f};
	for (int bins : {1, 4096, 65536}) {
		/* A weighted mean of the values: within them. */
		const double ranked = soft_percentile(tiny, 0.7, 5.0, bins);
		EXPECT_TRUE(ranked >= 0.0 && ranked <= 1e-38) << bins << ": " << ranked;
		std::vector<float> w;
		soft_percentile_value_weights(tiny, 0.7, 5.0, bins, &w);
		ASSERT_EQ(w.size(), tiny.size());
		for (float x : w)
			EXPECT_TRUE(std::isfinite(x) && x >= 0.0f);
	}
}

TEST(SoftPercentile, HistogramMatchesExactSort)
{
	const std::vector<float> g = gradient_values(2);
	const double params[][2] = {{0.7, 5.0}, {0.5, 7.0}, {0.9, 5.0}, {0.00001, 7.0}, {1.0, 7.0}};
	for (const auto &pk : params) {
		const double exact = soft_percentile(g, pk[0], pk[1], 0);
		const double ranked = soft_percentile(g, pk[0], pk[1]);
		ASSERT_GT(exact, 0.0);
		EXPECT_LT(std::fabs(ranked - exact) / exact, 1e-3)
			<< "p " << pk[0] << " k " << pk[1] << ": " << ranked << " vs " << exact;
	}
}

TEST(SoftPercentile, MonotoneInP)
{
	const std::vector<float> g = gradient_values(3);
	double last = -1.0;
	for (double p = 0.05; p <= 1.0; p += 0.05) {
		const double v = soft_percentile(g, p, 5.0);
		EXPECT_GT(v, last) << "p " << p;
		last = v;
	}
}

/* The weights are cached per (S, p, k): switching sizes must not reuse stale ones. */
TEST(SoftPercentile, SizeChangesBetweenCalls)
{
	const std::vector<float> a = gradient_values(4);
	const std::vector<float> b(a.begin(), a.begin() + 1000);
	const double first = soft_percentile(a, 0.7, 5.0);
	EXPECT_NEAR(soft_percentile(b, 0.7, 5.0), soft_percentile(b, 0.7, 5.0, 0),
		    1e-3 * soft_percentile(b, 0.7, 5.0, 0));
	EXPECT_EQ(soft_percentile(a, 0.7, 5.0), first);
	EXPECT_NE(soft_percentile(a, 0.6, 5.0), first);
}

TEST(SoftPercentile, ValueWeightsReproduceThePercentile)
{
	const std::vector<float> g = gradient_values(5);
	for (int bins : {4096, 0}) {
		std::vector<float> w;
		soft_percentile_value_weights(g, 0.7, 5.0, bins, &w);
		ASSERT_EQ(w.size(), g.size());
		double total = 0.0, weighted = 0.0;
		for (std::size_t i = 0; i < g.size(); i++) {
			total += w[i];
			weighted += static_cast<double>(w[i]) * g[i];
		}
		const double direct = soft_percentile(g, 0.7, 5.0, bins);
		EXPECT_NEAR(total, 1.0, 1e-4) << "bins " << bins;
		EXPECT_NEAR(weighted, direct, 1e-5 * direct) << "bins " << bins;
	}

	/* By hand (values {5, 0, 10, 1}, weights of ranks 3, 1, 4, 2 from WeightsByHand). */
	std::vector<float> w;
	soft_percentile_value_weights({5.0f, 0.0f, 10.0f, 1.0f}, 0.5, 1.0, 0, &w);
	EXPECT_NEAR(w[0], 0.292893, 1e-6);
	EXPECT_NEAR(w[1], 0.292893, 1e-6);
	EXPECT_NEAR(w[2], 0.0, 1e-7);
	EXPECT_NEAR(w[3], 0.414214, 1e-6);

	/* Ties share: all zero values split the weight evenly. */
	soft_percentile_value_weights(std::vector<float>(4, 0.0f), 0.5, 1.0, 4096, &w);
	for (float v : w)
		EXPECT_FLOAT_EQ(v, 0.25f);
}

/* The vectorised bin indices give the scalar loop's weights to the bit, at
 * sizes that leave a remainder, with ties, zeros and one large outlier. */
TEST(SoftPercentile, FastBinsMatchTheReference)
{
	cv::RNG rng(18);
	for (int n : {1, 7, 8, 9, 255, 64001}) {
		std::vector<float> v(static_cast<std::size_t>(n));
		for (float &x : v)
			x = rng.uniform(0, 4) == 0 ? 0.0f : static_cast<float>(rng.uniform(0.0, 1.0));
		v[static_cast<std::size_t>(n) / 2] = 1e6f;
		std::vector<float> fast, reference;
		soft_percentile_value_weights(v, 0.7, 5.0, 4096, &fast);
		set_reference_kernels(true);
		soft_percentile_value_weights(v, 0.7, 5.0, 4096, &reference);
		const double m_reference = soft_percentile(v, 0.7, 5.0, 4096);
		set_reference_kernels(false);
		EXPECT_EQ(fast, reference) << n;
		EXPECT_EQ(soft_percentile(v, 0.7, 5.0, 4096), m_reference) << n;
	}
}
