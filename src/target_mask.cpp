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
		      int height, cv::Mat *mask, cv::Rect *support)
{
	if (support)
		*support = cv::Rect();
	mask->create(height, width, CV_32FC1);
	mask->setTo(0.0f);
	if (width <= 0 || height <= 0)
		return false;

	const cv::Rect frame(0, 0, width, height);
	bool any = false;
	cv::Rect drawn;
	cv::Mat patch;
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
		const double sigma = shape.blur * side_px;
		/* Work on the quad's neighbourhood only: the blur reaches 4σ. */
		const int margin = sigma >= 0.3 ? static_cast<int>(std::ceil(4.0 * sigma)) + 1 : 1;
		const int x0 = static_cast<int>(std::floor(*std::min_element(px, px + 4))) - margin;
		const int y0 = static_cast<int>(std::floor(*std::min_element(py, py + 4))) - margin;
		const int x1 = static_cast<int>(std::ceil(*std::max_element(px, px + 4))) + margin;
		const int y1 = static_cast<int>(std::ceil(*std::max_element(py, py + 4))) + margin;
		if (x1 <= 0 || y1 <= 0 || x0 >= width || y0 >= height)
			continue;
		const cv::Rect around(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
		patch.create(around.height, around.width, CV_32FC1);
		patch.setTo(0.0f);
		double lx[4], ly[4];
		for (int i = 0; i < 4; i++) {
			lx[i] = px[i] - x0;
			ly[i] = py[i] - y0;
		}
		fill_quad(lx, ly, &patch);
		if (sigma >= 0.3)
			cv::GaussianBlur(patch, patch, cv::Size(0, 0), sigma, sigma, cv::BORDER_CONSTANT);
		const cv::Rect inside = around & frame;
		cv::Mat dst = (*mask)(inside);
		cv::max(dst, patch(inside - around.tl()), dst);
		drawn = any ? (drawn | inside) : inside;
		any = true;
	}
	if (support)
		*support = drawn;
	return any && cv::countNonZero((*mask)(drawn) > 1e-4f) > 0;
}

MeteringResult meter_with_mask(const cv::Mat &luma, const cv::Mat &mask)
{
	return meter_with_mask(luma, mask, cv::Rect(0, 0, luma.cols, luma.rows));
}

MeteringResult meter_with_mask(const cv::Mat &luma, const cv::Mat &mask, const cv::Rect &support)
{
	MeteringResult r;
	if (luma.empty() || luma.size() != mask.size() || luma.type() != CV_32FC1 ||
	    mask.type() != CV_32FC1)
		return r;
	const cv::Rect area = support & cv::Rect(0, 0, luma.cols, luma.rows);
	double sum_d = 0.0, sum_di = 0.0, sum_sat = 0.0, sum_dark = 0.0;
	for (int y = area.y; y < area.y + area.height; y++) {
		const float *l = luma.ptr<float>(y);
		const float *d = mask.ptr<float>(y);
		for (int x = area.x; x < area.x + area.width; x++) {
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
