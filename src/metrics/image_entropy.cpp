/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/metrics/image_entropy.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace autoexposure {

double image_entropy(const cv::Mat &luma01, int bins, const cv::Mat &mask)
{
	if (luma01.empty() || luma01.type() != CV_32FC1 || bins <= 0)
		return 0.0;
	const bool masked = !mask.empty();
	if (masked && (mask.type() != CV_8UC1 || mask.size() != luma01.size()))
		return 0.0;

	/* Bin b holds [b, b + 1) / bins; 1.0 and above go to the last bin,
	 * below 0 (and NaN) to the first. */
	thread_local std::vector<std::uint32_t> hist; /* no allocation per frame */
	hist.assign(static_cast<std::size_t>(bins), 0);
	const float scale = static_cast<float>(bins);
	for (int y = 0; y < luma01.rows; y++) {
		const float *p = luma01.ptr<float>(y);
		const std::uint8_t *m = masked ? mask.ptr<std::uint8_t>(y) : nullptr;
		for (int x = 0; x < luma01.cols; x++) {
			if (m && !m[x])
				continue;
			const float v = p[x] > 0.0f ? std::min(p[x], 1.0f) : 0.0f;
			hist[std::min(static_cast<int>(v * scale), bins - 1)]++;
		}
	}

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
