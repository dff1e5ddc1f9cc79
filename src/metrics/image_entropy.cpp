/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/metrics/image_entropy.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>


#include "autoexposure/metrics/reference_kernels.h"
#include "avx2.h"

namespace autoexposure {

namespace {

/* Bin b holds [b, b + 1) / bins; 1.0 and above go to the last bin, below 0
 * (and NaN) to the first. */
inline std::int32_t bin_of(float p, float scale, std::int32_t last)
{
	const float v = p > 0.0f ? std::min(p, 1.0f) : 0.0f;
	return std::min(static_cast<std::int32_t>(v * scale), last);
}

/*
 * bin_of() of a row. GCC 12 does not vectorise the clamp and the conversion
 * together: AVX2 intrinsics do (max_ps(p, 0) is 0 for NaN and p ≤ 0 alike,
 * so the same bins), the scalar loop takes the rest.
 */
#ifdef AE_AVX2_KERNELS
AE_AVX2 int bins_row_avx2(const float *p, int n, float scale,
						   std::int32_t last, std::int32_t *bin)
{
	const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
	const __m256 s = _mm256_set1_ps(scale);
	const __m256i top = _mm256_set1_epi32(last);
	int x = 0;
	for (; x + 8 <= n; x += 8) {
		const __m256 v = _mm256_min_ps(_mm256_max_ps(_mm256_loadu_ps(p + x), zero), one);
		const __m256i b = _mm256_cvttps_epi32(_mm256_mul_ps(v, s));
		_mm256_storeu_si256(reinterpret_cast<__m256i *>(bin + x), _mm256_min_epi32(b, top));
	}
	return x;
}
#endif

void bins_row(const float *p, int n, float scale, std::int32_t last, std::int32_t *bin)
{
	int x = 0;
#ifdef AE_AVX2_KERNELS
	if (cpu_has_avx2())
		x = bins_row_avx2(p, n, scale, last, bin);
#endif
	for (; x < n; x++)
		bin[x] = bin_of(p[x], scale, last);
}

} /* namespace */

double image_entropy(const cv::Mat &luma01, int bins, const cv::Mat &mask)
{
	if (luma01.empty() || luma01.type() != CV_32FC1 || bins <= 0)
		return 0.0;
	const bool masked = !mask.empty();
	if (masked && (mask.type() != CV_8UC1 || mask.size() != luma01.size()))
		return 0.0;

	/* Four interleaved histograms (no allocation per frame): a smooth
	 * region's pixels share a bin, and one counter would wait on each
	 * increment. */
	const std::size_t nb = static_cast<std::size_t>(bins);
	thread_local std::vector<std::uint32_t> hist;
	thread_local std::vector<std::int32_t> row_bins;
	hist.assign(4 * nb, 0);
	row_bins.resize(static_cast<std::size_t>(luma01.cols));
	const float scale = static_cast<float>(bins);
	const bool reference = reference_kernels();
	for (int y = 0; y < luma01.rows; y++) {
		const float *p = luma01.ptr<float>(y);
		const std::uint8_t *m = masked ? mask.ptr<std::uint8_t>(y) : nullptr;
		if (m || reference) {
			for (int x = 0; x < luma01.cols; x++) {
				if (m && !m[x])
					continue;
				hist[static_cast<std::size_t>(bin_of(p[x], scale, bins - 1))]++;
			}
			continue;
		}
		std::int32_t *b = row_bins.data();
		bins_row(p, luma01.cols, scale, bins - 1, b);
		int x = 0;
		for (; x + 4 <= luma01.cols; x += 4)
			for (int j = 0; j < 4; j++)
				hist[static_cast<std::size_t>(b[x + j]) + j * nb]++;
		for (; x < luma01.cols; x++)
			hist[static_cast<std::size_t>(b[x])]++;
	}
	for (std::size_t i = 0; i < nb; i++)
		hist[i] += hist[i + nb] + hist[i + 2 * nb] + hist[i + 3 * nb];
	hist.resize(nb);

	std::uint64_t total = 0;
	for (std::uint32_t n : hist)
		total += n;
	if (total == 0)
		return 0.0;
	double entropy = 0.0;
	for (std::uint32_t n : hist) {
		if (n == 0)
			continue;
		const double prob = static_cast<double>(n) / static_cast<double>(total);
		entropy -= prob * std::log2(prob);
	}
	return entropy;
}

} /* namespace autoexposure */
