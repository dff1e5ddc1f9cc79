/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/metrics/noise_estimate.h"
#include "../vector_clones.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

namespace autoexposure {

namespace {

/* Vectorised row kernels: see vector_clones.h. */

/* Added to the squared gradient of pixels outside [τ_l, τ_h]: never homogeneous. */
constexpr float kSaturatedMark = 1e30f;

/*
 * For the interior pixels x = 1 .. width − 2 of the row @p b (between @p a
 * and @p c): the squared Sobel magnitude (≥ kSaturatedMark where the pixel
 * is outside [low, high]) and |I ∗ M|. Arithmetic, not selects, so that GCC
 * vectorises it under -ftrapping-math.
 */
AE_VECTOR_CLONES
void noise_row(const float *a, const float *b, const float *c, int width, float low, float high,
	       float *gradient2, float *response)
{
	for (int x = 1; x < width - 1; x++) {
		const float gx = (a[x + 1] + 2.0f * b[x + 1] + c[x + 1]) -
				 (a[x - 1] + 2.0f * b[x - 1] + c[x - 1]);
		const float gy = (c[x - 1] + 2.0f * c[x] + c[x + 1]) -
				 (a[x - 1] + 2.0f * a[x] + a[x + 1]);
		/* M = [1 −2 1]ᵀ [1 −2 1]: second differences across, then down. */
		const float da = a[x - 1] - 2.0f * a[x] + a[x + 1];
		const float db = b[x - 1] - 2.0f * b[x] + b[x + 1];
		const float dc = c[x - 1] - 2.0f * c[x] + c[x + 1];
		const float r = da - 2.0f * db + dc;
		const int clipped = (b[x] < low) | (b[x] > high);
		gradient2[x - 1] = gx * gx + gy * gy + static_cast<float>(clipped) * kSaturatedMark;
		response[x - 1] = std::fabs(r);
	}
}

/*
 * The value of rank @p rank (0-based, ascending) among @p values ≥ 0: a
 * histogram of the top 12 bits (non-negative floats order like their bits)
 * finds the bucket holding the rank, a selection inside it the value.
 * Linear, where nth_element's unpredictable branches cost several times more.
 */
float select_rank(const std::vector<float> &values, std::size_t rank, std::vector<float> *bucket)
{
	constexpr int kShift = 20;
	thread_local std::vector<std::uint32_t> hist; /* no allocation per frame */
	hist.assign(std::size_t{1} << (32 - kShift), 0);
	for (float v : values) {
		std::uint32_t b;
		std::memcpy(&b, &v, sizeof(b));
		hist[b >> kShift]++;
	}
	std::size_t below = 0;
	std::uint32_t key = 0;
	while (below + hist[key] <= rank)
		below += hist[key++];

	bucket->clear();
	for (float v : values) {
		std::uint32_t b;
		std::memcpy(&b, &v, sizeof(b));
		if ((b >> kShift) == key)
			bucket->push_back(v);
	}
	const auto nth = bucket->begin() + static_cast<std::ptrdiff_t>(rank - below);
	std::nth_element(bucket->begin(), nth, bucket->end());
	return *nth;
}

/* Σ response and count over the pixels whose squared gradient is ≤ @p threshold. */
AE_VECTOR_CLONES
void sum_homogeneous(const float *gradient2, const float *response, std::size_t count,
		     float threshold, double *sum, std::size_t *used)
{
	/* Per-row partial sums in float: a row holds few hundred values. */
	float block_sum = 0.0f;
	std::uint32_t n = 0;
	for (std::size_t i = 0; i < count; i++) {
		const int take = gradient2[i] <= threshold;
		block_sum += static_cast<float>(take) * response[i];
		n += static_cast<std::uint32_t>(take);
	}
	*sum += block_sum;
	*used += n;
}

} /* namespace */

double noise_estimate(const cv::Mat &luma01, const NoiseEstimateParams &params)
{
	if (luma01.empty() || luma01.type() != CV_32FC1 || luma01.rows < 3 || luma01.cols < 3)
		return 0.0;

	/* Immerkær's sum runs over the interior, where the 3×3 kernels fit. */
	const int width = luma01.cols;
	const int inner = width - 2;
	const std::size_t count = static_cast<std::size_t>(inner) * (luma01.rows - 2);
	thread_local std::vector<float> gradient2, response, bucket;
	gradient2.resize(count);
	response.resize(count);
	bucket.reserve(count); /* its size varies from frame to frame: never a new block */
	const float low = static_cast<float>(params.low);
	const float high = static_cast<float>(params.high);
	for (int y = 1; y < luma01.rows - 1; y++) {
		const std::size_t at = static_cast<std::size_t>(y - 1) * inner;
		noise_row(luma01.ptr<float>(y - 1), luma01.ptr<float>(y), luma01.ptr<float>(y + 1),
			  width, low, high, &gradient2[at], &response[at]);
	}

	/*
	 * The p-th percentile of the gradient among unsaturated pixels: clipped
	 * areas have no gradient and would otherwise drag the threshold to 0
	 * and leave no homogeneous pixel with any noise in it.
	 */
	auto is_clipped = [](float g) { return g >= kSaturatedMark; };
	const std::size_t unsaturated =
		count - static_cast<std::size_t>(
				std::count_if(gradient2.begin(), gradient2.end(), is_clipped));
	if (unsaturated == 0)
		return 0.0;
	const double p = std::clamp(params.homogeneous_percentile, 0.0, 1.0);
	const std::size_t rank = std::min(
		unsaturated - 1,
		static_cast<std::size_t>(std::max(0.0, std::ceil(p * unsaturated) - 1.0)));
	const float threshold = select_rank(gradient2, rank, &bucket);

	double sum = 0.0;
	std::size_t used = 0;
	for (int y = 0; y < luma01.rows - 2; y++) {
		const std::size_t at = static_cast<std::size_t>(y) * inner;
		sum_homogeneous(&gradient2[at], &response[at], static_cast<std::size_t>(inner),
				threshold, &sum, &used);
	}
	/* Σ|I ∗ M| of unit white noise is 6 √(2/π) per pixel (M's 2-norm is 6). */
	const double kSqrtHalfPi = 1.2533141373155003;
	return kSqrtHalfPi * sum / (6.0 * static_cast<double>(used));
}

} /* namespace autoexposure */
