/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/target_mask.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace autoexposure {

NormalizedRect TargetQuad::bounds() const
{
	double min_x = corners[0], max_x = corners[0];
	double min_y = corners[1], max_y = corners[1];
	for (int i = 1; i < 4; i++) {
		min_x = std::min(min_x, corners[2 * i]);
		max_x = std::max(max_x, corners[2 * i]);
		min_y = std::min(min_y, corners[2 * i + 1]);
		max_y = std::max(max_y, corners[2 * i + 1]);
	}
	return NormalizedRect{min_x, min_y, max_x - min_x, max_y - min_y};
}

namespace {

/* Sets to 1 every pixel whose centre (x + ½, y + ½) lies strictly inside
 * the convex quad (either winding): exact coverage at any size. */
void fill_quad(const double px[4], const double py[4], cv::Mat *out)
{
	double area2 = 0.0;
	for (int i = 0; i < 4; i++) {
		const int j = (i + 1) % 4;
		area2 += px[i] * py[j] - px[j] * py[i];
	}
	if (!(std::fabs(area2) > 1e-12))
		return;
	const double sign = area2 > 0.0 ? 1.0 : -1.0;
	const int x0 = std::max(0, static_cast<int>(std::floor(*std::min_element(px, px + 4))));
	const int x1 = std::min(out->cols - 1, static_cast<int>(std::ceil(*std::max_element(px, px + 4))));
	const int y0 = std::max(0, static_cast<int>(std::floor(*std::min_element(py, py + 4))));
	const int y1 = std::min(out->rows - 1, static_cast<int>(std::ceil(*std::max_element(py, py + 4))));
	for (int y = y0; y <= y1; y++) {
		float *row = out->ptr<float>(y);
		const double sy = y + 0.5;
		for (int x = x0; x <= x1; x++) {
			const double sx = x + 0.5;
			bool inside = true;
			for (int i = 0; i < 4 && inside; i++) {
				const int j = (i + 1) % 4;
				const double cross = (px[j] - px[i]) * (sy - py[i]) - (py[j] - py[i]) * (sx - px[i]);
				inside = sign * cross > 0.0;
			}
			if (inside)
				row[x] = 1.0f;
		}
	}
}

} /* namespace */

bool draw_target_mask(const TargetList &targets, const TargetMaskShape &shape, int width,
		      int height, cv::Mat *mask)
{
	mask->create(height, width, CV_32FC1);
	mask->setTo(0.0f);
	if (width <= 0 || height <= 0)
		return false;

	cv::Mat one(height, width, CV_32FC1);
	bool any = false;
	for (const TargetQuad &t : targets) {
		double cx = 0.0, cy = 0.0;
		for (int i = 0; i < 4; i++) {
			cx += t.corners[2 * i] / 4.0;
			cy += t.corners[2 * i + 1] / 4.0;
		}
		double px[4], py[4];
		double side_px = 0.0;
		for (int i = 0; i < 4; i++) {
			px[i] = (cx + shape.enlarge * (t.corners[2 * i] - cx)) * width;
			py[i] = (cy + shape.enlarge * (t.corners[2 * i + 1] - cy)) * height;
		}
		for (int i = 0; i < 4; i++) {
			const int j = (i + 1) % 4;
			side_px += std::hypot(px[j] - px[i], py[j] - py[i]) / 4.0;
		}
		one.setTo(0.0f);
		fill_quad(px, py, &one);
		const double sigma = shape.blur * side_px;
		if (sigma >= 0.3)
			cv::GaussianBlur(one, one, cv::Size(0, 0), sigma, sigma, cv::BORDER_CONSTANT);
		cv::max(*mask, one, *mask);
		any = true;
	}
	return any && cv::countNonZero(*mask > 1e-4f) > 0;
}

MeteringResult meter_with_mask(const cv::Mat &luma, const cv::Mat &mask)
{
	MeteringResult r;
	if (luma.empty() || luma.size() != mask.size() || luma.type() != CV_32FC1 ||
	    mask.type() != CV_32FC1)
		return r;
	double sum_d = 0.0, sum_di = 0.0, sum_sat = 0.0, sum_dark = 0.0;
	for (int y = 0; y < luma.rows; y++) {
		const float *l = luma.ptr<float>(y);
		const float *d = mask.ptr<float>(y);
		for (int x = 0; x < luma.cols; x++) {
			const double w = d[x];
			sum_d += w;
			sum_di += w * l[x];
			sum_sat += l[x] >= 0.98f ? w : 0.0;
			sum_dark += l[x] <= 0.02f ? w : 0.0;
		}
	}
	if (sum_d <= 0.0)
		return r;
	r.weight = sum_d;
	r.mean = sum_di / sum_d;
	r.saturated_fraction = sum_sat / sum_d;
	r.dark_fraction = sum_dark / sum_d;
	return r;
}

} /* namespace autoexposure */
