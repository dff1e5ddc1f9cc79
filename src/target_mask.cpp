/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/target_mask.h"

#include <algorithm>
#include <cmath>
#include <vector>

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
	/* Clamped as doubles: a quad far larger than the patch has corners
	 * beyond any int. */
	const int x0 = static_cast<int>(std::max(0.0, std::floor(*std::min_element(px, px + 4))));
	const int x1 = static_cast<int>(
		std::min(out->cols - 1.0, std::ceil(*std::max_element(px, px + 4))));
	const int y0 = static_cast<int>(std::max(0.0, std::floor(*std::min_element(py, py + 4))));
	const int y1 = static_cast<int>(
		std::min(out->rows - 1.0, std::ceil(*std::max_element(py, py + 4))));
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

/* Clips the polygon (x, y) of @n vertices to [0, w] × [0, h]
 * (Sutherland–Hodgman); returns the vertex count left (0: no overlap).
 * The outputs hold at least n + 4 vertices. */
int clip_to_frame(const double *x, const double *y, int n, double w, double h, double *ox,
		  double *oy)
{
	double ax[8], ay[8], bx[8], by[8];
	std::copy(x, x + n, ax);
	std::copy(y, y + n, ay);
	for (int edge = 0; edge < 4 && n > 0; edge++) {
		/* Signed distance inside the edge: ≥ 0 is kept. */
		auto dist = [edge, w, h](double px, double py) {
			switch (edge) {
			case 0: return px;
			case 1: return w - px;
			case 2: return py;
			default: return h - py;
			}
		};
		int m = 0;
		for (int i = 0; i < n; i++) {
			const int j = (i + 1) % n;
			const double di = dist(ax[i], ay[i]), dj = dist(ax[j], ay[j]);
			if (di >= 0.0 && m < 8) {
				bx[m] = ax[i];
				by[m++] = ay[i];
			}
			if ((di >= 0.0) != (dj >= 0.0) && m < 8) {
				const double t = di / (di - dj);
				bx[m] = ax[i] + t * (ax[j] - ax[i]);
				by[m++] = ay[i] + t * (ay[j] - ay[i]);
			}
		}
		n = m;
		std::copy(bx, bx + n, ax);
		std::copy(by, by + n, ay);
	}
	std::copy(ax, ax + n, ox);
	std::copy(ay, ay + n, oy);
	return n;
}

/* Blurs @patch (zero outside it) with σ as cv::GaussianBlur does, but with
 * the kernel cut to what can reach from one side of the patch to the other:
 * the same values, at a cost bounded by the patch rather than by σ. */
void blur_patch(cv::Mat *patch, double sigma)
{
	const int ksize = cvRound(sigma * 4 * 2 + 1) | 1; /* GaussianBlur's for CV_32F */
	const int radius = ksize / 2;
	if (radius < patch->cols && radius < patch->rows) {
		cv::GaussianBlur(*patch, *patch, cv::Size(0, 0), sigma, sigma, cv::BORDER_CONSTANT);
		return;
	}
	const cv::Mat k = cv::getGaussianKernel(ksize, sigma, CV_32F);
	const int rx = std::min(radius, patch->cols - 1);
	const int ry = std::min(radius, patch->rows - 1);
	const cv::Mat kx = k.rowRange(radius - rx, radius + rx + 1);
	const cv::Mat ky = k.rowRange(radius - ry, radius + ry + 1);
	cv::sepFilter2D(*patch, *patch, CV_32F, kx, ky, cv::Point(-1, -1), 0.0, cv::BORDER_CONSTANT);
}

/* One target laid out on the grid: its enlarged quad in pixels, its blur
 * and the patch that holds both. */
struct TargetPlan {
	double px[4], py[4];
	double sigma;
	cv::Rect around;
};

bool plan_target(const TargetQuad &t, const TargetMaskShape &shape, int width, int height,
		 TargetPlan *plan)
{
	/* Corners a million frames away are no detection: clamped there,
	 * every product below stays finite. NaN is no position at all. */
	constexpr double kFar = 1e6;
	double qx[4], qy[4];
	double cx = 0.0, cy = 0.0;
	bool finite = true;
	for (int i = 0; i < 4; i++) {
		finite = finite && !std::isnan(t.corners[2 * i]) && !std::isnan(t.corners[2 * i + 1]);
		qx[i] = std::clamp(t.corners[2 * i], -kFar, kFar);
		qy[i] = std::clamp(t.corners[2 * i + 1], -kFar, kFar);
		cx += qx[i] / 4.0;
		cy += qy[i] / 4.0;
	}
	double *px = plan->px, *py = plan->py;
	for (int i = 0; i < 4; i++) {
		px[i] = (cx + shape.enlarge * (qx[i] - cx)) * width;
		py[i] = (cy + shape.enlarge * (qy[i] - cy)) * height;
		finite = finite && std::isfinite(px[i]) && std::isfinite(py[i]);
	}
	if (!finite)
		return false;
	/* The target is the part of it in the frame, as metric_region()
	 * has it for the other methods: its size sets the blur, and the
	 * work is bounded by the frame, not by the quad. */
	double vx[8], vy[8];
	const int n = clip_to_frame(px, py, 4, width, height, vx, vy);
	if (n < 3)
		return false;
	double side_px = 0.0;
	for (int i = 0; i < n; i++) {
		const int j = (i + 1) % n;
		side_px += std::hypot(vx[j] - vx[i], vy[j] - vy[i]) / 4.0;
	}
	plan->sigma = shape.blur * side_px;
	/* Work on the quad's neighbourhood only: the blur reaches 4σ. */
	const double margin = plan->sigma >= 0.3 ? std::ceil(4.0 * plan->sigma) + 1.0 : 1.0;
	const double x0 = std::max(0.0, std::floor(*std::min_element(vx, vx + n)) - margin);
	const double y0 = std::max(0.0, std::floor(*std::min_element(vy, vy + n)) - margin);
	const double x1 = std::min(width - 1.0, std::ceil(*std::max_element(vx, vx + n)) + margin);
	const double y1 = std::min(height - 1.0, std::ceil(*std::max_element(vy, vy + n)) + margin);
	if (x1 < x0 || y1 < y0)
		return false;
	plan->around = cv::Rect(static_cast<int>(x0), static_cast<int>(y0),
				static_cast<int>(x1 - x0) + 1, static_cast<int>(y1 - y0) + 1);
	return true;
}

/* Pixel-taps of drawing @p: the patch filled and combined (about 16 taps
 * a pixel), then blurred; a kernel cut to the patch (blur_patch) runs
 * about half as fast a tap as cv::GaussianBlur's. */
double plan_cost(const TargetPlan &p)
{
	double taps = 16.0;
	if (p.sigma >= 0.3) {
		const double ksize = 8.0 * p.sigma + 1.0;
		const bool cut = ksize / 2 >= p.around.width || ksize / 2 >= p.around.height;
		taps += (cut ? 2.0 : 1.0) * (std::min(ksize, double(p.around.width)) +
					     std::min(ksize, double(p.around.height)));
	}
	return double(p.around.area()) * taps;
}

/* What drawing every target exactly may cost, in pixel-taps (about
 * 30–40 ms on one core): many large targets, or one that fills a large
 * frame with a wide blur, are drawn on a coarser grid instead. Ordinary
 * frames (a few tags) stay far below it and are drawn exactly. */
constexpr double kExactBudget = 3e8;
/* The coarse grid never goes below this many pixels across. */
constexpr int kCoarseMinSide = 16;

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

	std::vector<TargetPlan> plans;
	plans.reserve(targets.size());
	double cost = 0.0;
	for (const TargetQuad &t : targets) {
		TargetPlan p;
		if (plan_target(t, shape, width, height, &p)) {
			plans.push_back(p);
			cost += plan_cost(p);
		}
	}
	if (plans.empty())
		return false;

	/* Over budget: draw at a scale where it fits and resize. The cost
	 * goes with the scale cubed (area × blur taps); the blur is relative
	 * to the target's size, so the mask is the same up to the grid. */
	const double scale = std::cbrt(kExactBudget / cost);
	if (scale < 1.0) {
		const int cw = std::max(std::min(width, kCoarseMinSide), int(std::lround(width * scale)));
		const int ch = std::max(std::min(height, kCoarseMinSide), int(std::lround(height * scale)));
		if (cw < width || ch < height) {
			cv::Mat coarse;
			cv::Rect coarse_support;
			const bool any = draw_target_mask(targets, shape, cw, ch, &coarse, &coarse_support);
			if (!any)
				return false;
			cv::resize(coarse, *mask, cv::Size(width, height), 0.0, 0.0, cv::INTER_LINEAR);
			if (support) {
				const double sx = double(width) / cw, sy = double(height) / ch;
				const int x0 = int(std::floor((coarse_support.x - 1) * sx));
				const int y0 = int(std::floor((coarse_support.y - 1) * sy));
				const int x1 = int(std::ceil((coarse_support.br().x + 1) * sx));
				const int y1 = int(std::ceil((coarse_support.br().y + 1) * sy));
				*support = cv::Rect(x0, y0, x1 - x0, y1 - y0) & cv::Rect(0, 0, width, height);
			}
			return true;
		}
	}

	const cv::Rect frame(0, 0, width, height);
	bool any = false;
	cv::Rect drawn;
	cv::Mat patch;
	for (const TargetPlan &p : plans) {
		const cv::Rect &around = p.around;
		patch.create(around.height, around.width, CV_32FC1);
		patch.setTo(0.0f);
		double lx[4], ly[4];
		for (int i = 0; i < 4; i++) {
			lx[i] = p.px[i] - around.x;
			ly[i] = p.py[i] - around.y;
		}
		fill_quad(lx, ly, &patch);
		if (p.sigma >= 0.3)
			blur_patch(&patch, p.sigma);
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
