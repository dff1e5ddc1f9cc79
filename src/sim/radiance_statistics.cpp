/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/radiance_statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <opencv2/core.hpp>

namespace autoexposure::sim {

cv::Mat luminance_rec709(const cv::Mat &bgr)
{
	CV_Assert(bgr.type() == CV_32FC3);
	cv::Mat y;
	/* One output channel from B, G, R: the 709 weights in BGR order. */
	cv::transform(bgr, y, cv::Matx13f(0.0722f, 0.7152f, 0.2126f));
	return y;
}

double percentile(const cv::Mat &values, double percent)
{
	CV_Assert(values.depth() == CV_32F);
	std::vector<float> v;
	v.reserve(values.total() * values.channels());
	for (int y = 0; y < values.rows; y++) {
		const float *row = values.ptr<float>(y);
		v.insert(v.end(), row, row + values.cols * values.channels());
	}
	if (v.empty())
		return 0.0;
	double rank = std::min(100.0, std::max(0.0, percent)) / 100.0 * (v.size() - 1);
	auto nth = v.begin() + static_cast<std::ptrdiff_t>(std::floor(rank));
	std::nth_element(v.begin(), nth, v.end());
	return *nth;
}

double dynamic_range_stops(const cv::Mat &luminance, double low_percent, double high_percent)
{
	double lo = percentile(luminance, low_percent);
	double hi = percentile(luminance, high_percent);
	if (lo <= 0.0)
		return std::numeric_limits<double>::infinity();
	return std::log2(hi / lo);
}

} /* namespace autoexposure::sim */
