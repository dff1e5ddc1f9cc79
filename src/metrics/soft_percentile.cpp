/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/metrics/soft_percentile.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>


#include "autoexposure/metrics/reference_kernels.h"
#include "avx2.h"

namespace autoexposure {

namespace {

constexpr double kPi = 3.14159265358979323846;

/*
 * Unnormalised W(i), i = 1..S. The rising branch only runs when i ≤ pS, so
 * pS ≥ 1 there; the falling one only when i > pS, so S − pS > 0: neither
 * divides by zero, whatever p.
 */
double raw_weight(int i, int count, double p, double k)
{
	const double ps = p * count;
	if (i <= ps)
		return std::pow(std::sin(kPi * i / (2.0 * ps)), k);
	const double s = std::sin(kPi / 2.0 - kPi * (i - ps) / (2.0 * (count - ps)));
	return std::pow(std::max(s, 0.0), k);
}

/*
 * Σ_{j ≤ i} W(j) for i = 0..S, normalised. Kept per thread for the last
 * (S, p, k): the working size stays the same from frame to frame, and the
 * sines are the expensive part of a histogram-ranked percentile.
 */
const std::vector<double> &cumulative_weights(int count, double p, double k)
{
	struct Cache {
		int count = -1;
		double p = 0.0, k = 0.0;
		std::vector<double> cumulative;
	};
	thread_local Cache cache;
	if (cache.count == count && cache.p == p && cache.k == k)
		return cache.cumulative;

	const std::vector<double> w = soft_percentile_weights(count, p, k);
	cache.cumulative.assign(static_cast<std::size_t>(count) + 1, 0.0);
	for (int i = 0; i < count; i++)
		cache.cumulative[i + 1] = cache.cumulative[i] + w[i];
	cache.count = count;
	cache.p = p;
	cache.k = k;
	return cache.cumulative;
}

} /* namespace */

std::vector<double> soft_percentile_weights(int count, double p, double k)
{
	if (count <= 0)
		return {};
	p = std::clamp(p, 0.0, 1.0);
	std::vector<double> w(static_cast<std::size_t>(count));
	double total = 0.0;
	for (int i = 1; i <= count; i++) {
		w[i - 1] = raw_weight(i, count, p, k);
		total += w[i - 1];
	}
	/* Only S = 1 with p < 1 (its single falling weight is sin 0) sums to 0. */
	if (!(total > 0.0) || !std::isfinite(total)) {
		std::fill(w.begin(), w.end(), 1.0 / count);
		return w;
	}
	for (double &v : w)
		v /= total;
	return w;
}

namespace {

/* min(⌊max(v, 0) · to_bin⌋, last) of each value. */
inline std::int32_t bin_index(float v, float to_bin, std::int32_t last)
{
	return std::min(static_cast<std::int32_t>(std::max(v, 0.0f) * to_bin), last);
}

/*
 * bin_index() of @p count values into @p bin. GCC 12 does not vectorise the
 * clamp and the conversion together: AVX2 intrinsics do (the same
 * operations, so the same bins), the scalar loop takes the rest.
 */
#ifdef AE_AVX2_KERNELS
AE_AVX2 std::size_t bin_indices_avx2(const float *values,
							     std::size_t count, float to_bin,
							     std::int32_t last, std::int32_t *bin)
{
	const __m256 zero = _mm256_setzero_ps(), scale = _mm256_set1_ps(to_bin);
	const __m256i top = _mm256_set1_epi32(last);
	std::size_t i = 0;
	for (; i + 8 <= count; i += 8) {
		const __m256 v = _mm256_max_ps(_mm256_loadu_ps(values + i), zero);
		const __m256i b = _mm256_cvttps_epi32(_mm256_mul_ps(v, scale));
		_mm256_storeu_si256(reinterpret_cast<__m256i *>(bin + i), _mm256_min_epi32(b, top));
	}
	return i;
}
#endif

void bin_indices(const float *values, std::size_t count, float to_bin, std::int32_t last,
		 std::int32_t *bin)
{
	std::size_t i = 0;
#ifdef AE_AVX2_KERNELS
	if (cpu_has_avx2() && !reference_kernels())
		i = bin_indices_avx2(values, count, to_bin, last, bin);
#endif
	for (; i < count; i++)
		bin[i] = bin_index(values[i], to_bin, last);
}

/*
 * Histogram ranking over [0, max of @p values]: each value's bin in
 * @p bin_of, and in @p bin_weight the mean weight of the ranks each bin
 * occupies (ranks first+1 .. first+n for a bin of n values above first
 * smaller ones). Returns false when no value is above 0.
 */
bool rank_by_histogram(const std::vector<float> &values, double p, double k, int bins,
		       std::vector<std::int32_t> *bin_of, std::vector<double> *bin_weight)
{
	const std::size_t count = values.size();
	/* Eight running maxima: a plain max_element does not vectorise. */
	float lane_max[8] = {};
	std::size_t i = 0;
	for (; i + 8 <= count; i += 8)
		for (int j = 0; j < 8; j++)
			lane_max[j] = std::max(lane_max[j], values[i + j]);
	float max = *std::max_element(lane_max, lane_max + 8);
	for (; i < count; i++)
		max = std::max(max, values[i]);
	if (!(max > 0.0f))
		return false;

	/*
	 * Bins of width max / bins; max itself goes to the last one. Below
	 * max ≈ bins / FLT_MAX the scale would overflow to inf (and 0 · inf
	 * to NaN, cast to an index out of the histogram): such tiny values
	 * share wider bins instead.
	 */
	const float to_bin = static_cast<float>(std::min(
		static_cast<double>(bins) / max, static_cast<double>(std::numeric_limits<float>::max())));
	bin_of->resize(count);
	bin_indices(values.data(), count, to_bin, bins - 1, bin_of->data());

	/* Two interleaved histograms: runs of one bin (flat areas) would
	 * otherwise wait on their own increments. */
	thread_local std::vector<std::uint32_t> hist;
	hist.assign(2 * static_cast<std::size_t>(bins), 0);
	const std::int32_t *bin = bin_of->data();
	i = 0;
	if (!reference_kernels()) {
		/* Most gradients of a frame fall in bin 0 (its flat areas): a run
		 * of 8 of them is counted at once. */
		constexpr std::size_t kRun = 8;
		for (; i + kRun <= count; i += kRun) {
			std::int32_t any = 0;
			for (std::size_t j = 0; j < kRun; j++)
				any |= bin[i + j];
			if (any == 0) {
				hist[0] += kRun;
				continue;
			}
			for (std::size_t j = 0; j < kRun; j += 2) {
				hist[2 * bin[i + j]]++;
				hist[2 * bin[i + j + 1] + 1]++;
			}
		}
	}
	for (; i + 2 <= count; i += 2) {
		hist[2 * bin[i]]++;
		hist[2 * bin[i + 1] + 1]++;
	}
	if (i < count)
		hist[2 * bin[i]]++;

	const std::vector<double> &cumulative = cumulative_weights(static_cast<int>(count), p, k);
	bin_weight->assign(static_cast<std::size_t>(bins), 0.0);
	std::size_t first = 0;
	for (int b = 0; b < bins; b++) {
		const std::size_t n = hist[2 * b] + hist[2 * b + 1];
		if (n == 0)
			continue;
		(*bin_weight)[b] = (cumulative[first + n] - cumulative[first]) / static_cast<double>(n);
		first += n;
	}
	return true;
}

} /* namespace */

double soft_percentile(const std::vector<float> &values, double p, double k, int bins)
{
	const int count = static_cast<int>(values.size());
	if (count == 0)
		return 0.0;

	if (bins <= 0) {
		std::vector<float> sorted(values);
		std::sort(sorted.begin(), sorted.end());
		const std::vector<double> w = soft_percentile_weights(count, p, k);
		double sum = 0.0;
		for (int i = 0; i < count; i++)
			sum += w[i] * sorted[i];
		return sum;
	}

	/* Kept per thread: no allocation per frame. */
	thread_local std::vector<std::int32_t> bin_of;
	thread_local std::vector<double> bin_weight;
	/* All values 0 (gradients are ≥ 0): every weighted sum is 0. */
	if (!rank_by_histogram(values, p, k, bins, &bin_of, &bin_weight))
		return 0.0;
	/* Four running sums: one would wait on each addition. */
	double sum[4] = {};
	int i = 0;
	for (; i + 4 <= count; i += 4)
		for (int j = 0; j < 4; j++)
			sum[j] += bin_weight[bin_of[i + j]] * values[i + j];
	for (; i < count; i++)
		sum[0] += bin_weight[bin_of[i]] * values[i];
	return (sum[0] + sum[1]) + (sum[2] + sum[3]);
}

void soft_percentile_value_weights(const std::vector<float> &values, double p, double k,
				   int bins, std::vector<float> *weights)
{
	const int count = static_cast<int>(values.size());
	weights->resize(values.size());
	if (count == 0)
		return;

	if (bins <= 0) {
		std::vector<int> order(values.size());
		for (int i = 0; i < count; i++)
			order[i] = i;
		std::sort(order.begin(), order.end(),
			  [&](int a, int b) { return values[a] < values[b]; });
		const std::vector<double> w = soft_percentile_weights(count, p, k);
		for (int r = 0; r < count; r++)
			(*weights)[order[r]] = static_cast<float>(w[r]);
		return;
	}

	/* Kept per thread: no allocation per frame. */
	thread_local std::vector<std::int32_t> bin_of;
	thread_local std::vector<double> bin_weight;
	if (!rank_by_histogram(values, p, k, bins, &bin_of, &bin_weight)) {
		/* All values tie: they share the weight equally. */
		std::fill(weights->begin(), weights->end(), 1.0f / count);
		return;
	}
	for (int i = 0; i < count; i++)
		(*weights)[i] = static_cast<float>(bin_weight[bin_of[i]]);
}

} /* namespace autoexposure */
