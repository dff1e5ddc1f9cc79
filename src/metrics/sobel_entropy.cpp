/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/metrics/sobel_entropy.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <opencv2/core/hal/hal.hpp>

#include "../vector_clones.h"

namespace autoexposure {

namespace {

/* OpenCV's BORDER_REFLECT_101 (cv::Sobel's default): −1 → 1, n → n − 2. */
inline int reflect_101(int i, int n)
{
	if (n == 1)
		return 0;
	return i < 0 ? -i : (i >= n ? 2 * n - 2 - i : i);
}

/*
 * The 3×3 Sobel derivatives at column x of the rows @p up, @p mid, @p dn,
 * with the columns @p l and @p r either side, summed in the order of
 * cv::Sobel's separable float passes (row filter, then column filter), so
 * that the values are the same to the bit.
 */
inline __attribute__((always_inline)) void sobel_at(const float *up, const float *mid,
						     const float *dn, int l, int x, int r,
						     float *gx, float *gy)
{
	const float d0 = up[r] - up[l], d1 = mid[r] - mid[l], d2 = dn[r] - dn[l];
	*gx = (d0 + d2) + 2.0f * d1;
	const float s0 = (up[l] + up[r]) + 2.0f * up[x];
	const float s2 = (dn[l] + dn[r]) + 2.0f * dn[x];
	*gy = s2 - s0;
}

/* One output row of both derivatives; the interior loop vectorises. */
AE_VECTOR_CLONES
void sobel_row(const float *up, const float *mid, const float *dn, int n, float *gx, float *gy)
{
	sobel_at(up, mid, dn, reflect_101(-1, n), 0, reflect_101(1, n), &gx[0], &gy[0]);
	for (int x = 1; x < n - 1; x++)
		sobel_at(up, mid, dn, x - 1, x, x + 1, &gx[x], &gy[x]);
	if (n > 1)
		sobel_at(up, mid, dn, n - 2, n - 1, reflect_101(n, n), &gx[n - 1], &gy[n - 1]);
}

/* Bin indices of one row of magnitudes: floor(m · scale), clipped to @p last. */
AE_VECTOR_CLONES
void bin_row(const float *mag, int n, float scale, float last, std::int32_t *bin)
{
	for (int x = 0; x < n; x++) {
		const float v = mag[x] * scale;
		/* NaN (and negatives, none from a magnitude) go to bin 0. */
		bin[x] = static_cast<std::int32_t>(v > 0.0f ? std::min(v, last) : 0.0f);
	}
}

} /* namespace */

std::vector<double> sobel_gradient_histogram(const cv::Mat &luma01, int bins, double full_scale)
{
	if (luma01.empty() || luma01.type() != CV_32FC1 || bins < 1 || !(full_scale > 0.0))
		return {};
	/*
	 * One pass over the rows: each row's derivatives, magnitudes and bins go
	 * through row buffers that stay in L1, instead of three image-sized
	 * buffers (two cv::Sobel passes and cv::magnitude). The magnitude is
	 * OpenCV's own row kernel, so the histogram is cv::Sobel + cv::magnitude's.
	 */
	const int rows = luma01.rows, cols = luma01.cols;
	thread_local std::vector<float> buf;
	thread_local std::vector<std::int32_t> bin;
	buf.resize(3 * static_cast<std::size_t>(cols));
	bin.resize(static_cast<std::size_t>(cols));
	float *gx = buf.data(), *gy = gx + cols, *mag = gy + cols;

	/*
	 * Four interleaved histograms: consecutive pixels of a smooth region hit
	 * the same bin, and one counter would serialise on its increments. Most
	 * pixels of a frame are in bin 0 (80 % in the simulated room at 320 px):
	 * a run of 8 of them is counted at once.
	 */
	constexpr int kRun = 8;
	const std::size_t nb = static_cast<std::size_t>(bins);
	std::vector<std::uint32_t> counts(4 * nb, 0);
	std::uint64_t zeros = 0;
	const float scale = static_cast<float>(bins / full_scale);
	const float last = static_cast<float>(bins - 1);
	for (int y = 0; y < rows; y++) {
		sobel_row(luma01.ptr<float>(reflect_101(y - 1, rows)), luma01.ptr<float>(y),
			  luma01.ptr<float>(reflect_101(y + 1, rows)), cols, gx, gy);
		cv::hal::magnitude32f(gx, gy, mag, cols);
		bin_row(mag, cols, scale, last, bin.data());
		const std::int32_t *b = bin.data();
		int x = 0;
		for (; x + kRun <= cols; x += kRun) {
			std::int32_t any = 0;
			for (int k = 0; k < kRun; k++)
				any |= b[x + k];
			if (any == 0) {
				zeros += kRun;
				continue;
			}
			for (int k = 0; k < kRun; k += 4) {
				counts[static_cast<std::size_t>(b[x + k])]++;
				counts[nb + static_cast<std::size_t>(b[x + k + 1])]++;
				counts[2 * nb + static_cast<std::size_t>(b[x + k + 2])]++;
				counts[3 * nb + static_cast<std::size_t>(b[x + k + 3])]++;
			}
		}
		for (; x < cols; x++)
			counts[static_cast<std::size_t>(b[x])]++;
	}
	counts[0] += static_cast<std::uint32_t>(zeros);
	const double n = static_cast<double>(luma01.total());
	std::vector<double> hist(nb);
	for (std::size_t k = 0; k < nb; k++)
		hist[k] = (counts[k] + counts[nb + k] + counts[2 * nb + k] + counts[3 * nb + k]) / n;
	return hist;
}

double histogram_entropy(const std::vector<double> &histogram)
{
	double h = 0.0;
	for (double p : histogram)
		if (p > 0.0)
			h -= p * std::log2(p);
	return h;
}

double sobel_gradient_entropy(const cv::Mat &luma01, int bins, double full_scale)
{
	return histogram_entropy(sobel_gradient_histogram(luma01, bins, full_scale));
}

double bhattacharyya_coefficient(const std::vector<double> &p, const std::vector<double> &q)
{
	if (p.empty() || p.size() != q.size())
		return 0.0;
	double bc = 0.0;
	for (std::size_t u = 0; u < p.size(); u++)
		if (p[u] > 0.0 && q[u] > 0.0)
			bc += std::sqrt(p[u] * q[u]);
	return bc;
}

} /* namespace autoexposure */
