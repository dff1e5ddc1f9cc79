/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "line_measure.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace autoexposure::bench {

namespace {

constexpr double kPi = 3.14159265358979323846;

/* θ into [0, π), flipping ρ's sign with each half turn. */
PolarLine normalised(double rho_px, double theta_rad)
{
	while (theta_rad < 0.0) {
		theta_rad += kPi;
		rho_px = -rho_px;
	}
	while (theta_rad >= kPi) {
		theta_rad -= kPi;
		rho_px = -rho_px;
	}
	PolarLine line;
	line.rho_px = rho_px;
	line.theta_rad = theta_rad;
	return line;
}

} /* namespace */

HoughLineDetector::HoughLineDetector(const LineDetectorOptions &options)
	: options_(options), theta_step_rad_(options.theta_step_deg * kPi / 180.0)
{
}

void HoughLineDetector::prepare(int width, int height)
{
	if (width == width_ && height == height_)
		return;
	width_ = width;
	height_ = height;
	/* cv::HoughLines' sizes (imgproc/src/hough.cpp), so the votes agree. */
	theta_bins_ = static_cast<int>(std::floor(kPi / theta_step_rad_)) + 1;
	if (theta_bins_ > 1 && std::fabs(kPi - (theta_bins_ - 1) * theta_step_rad_) < theta_step_rad_ / 2)
		theta_bins_--;
	rho_bins_ = static_cast<int>(std::lround((2.0 * (width + height) + 1.0) / options_.rho_step_px));
	cos_.resize(theta_bins_);
	sin_.resize(theta_bins_);
	const float inverse_rho = static_cast<float>(1.0 / options_.rho_step_px);
	/* The angle summed in float as cv::HoughLines does: the same rounding of every vote. */
	float angle = 0.0f;
	for (int n = 0; n < theta_bins_; n++, angle += static_cast<float>(theta_step_rad_)) {
		cos_[n] = static_cast<float>(std::cos(static_cast<double>(angle)) * inverse_rho);
		sin_[n] = static_cast<float>(std::sin(static_cast<double>(angle)) * inverse_rho);
	}
	votes_.create(theta_bins_, rho_bins_, CV_32SC1);
}

double HoughLineDetector::theta_of_row(int row) const
{
	return row * theta_step_rad_;
}

double HoughLineDetector::rho_of_column(int column) const
{
	return (column - (rho_bins_ - 1) * 0.5) * options_.rho_step_px;
}

std::vector<PolarLine> HoughLineDetector::detect(const ImageView &gray8)
{
	const cv::Mat gray(gray8.height, gray8.width, CV_8UC1, const_cast<std::uint8_t *>(gray8.data),
			   static_cast<std::size_t>(gray8.stride_bytes));
	return detect(gray);
}

std::vector<PolarLine> HoughLineDetector::detect(const cv::Mat &gray8)
{
	CV_Assert(gray8.type() == CV_8UC1);
	cv::Canny(gray8, edges_, options_.canny_low, options_.canny_high);
	return lines_from_edges(edges_);
}

std::vector<PolarLine> HoughLineDetector::lines_from_edges(const cv::Mat &edges)
{
	CV_Assert(edges.type() == CV_8UC1);
	prepare(edges.cols, edges.rows);
	votes_.setTo(0);

	std::vector<cv::Point> points;
	cv::findNonZero(edges, points);
	const int offset = (rho_bins_ - 1) / 2;
	/* Angle by angle: one accumulator row stays in cache for every point. */
	for (int n = 0; n < theta_bins_; n++) {
		int *row = votes_.ptr<int>(n);
		const float c = cos_[n], s = sin_[n];
		for (const cv::Point &p : points)
			row[cvRound(p.x * c + p.y * s) + offset]++;
	}

	/*
	 * Peaks: at least the threshold, not below any cell of the window,
	 * and above the cells that come first in row-major order, so that a
	 * plateau gives one line. Rows past either end of θ wrap with ρ
	 * mirrored.
	 */
	const int half = options_.peak_window / 2;
	std::vector<std::pair<int, int>> peaks; /* (row, column) */
	for (int n = 0; n < theta_bins_; n++) {
		const int *row = votes_.ptr<int>(n);
		for (int r = 0; r < rho_bins_; r++) {
			const int v = row[r];
			if (v < options_.vote_threshold)
				continue;
			const long self = static_cast<long>(n) * rho_bins_ + r;
			bool peak = true;
			for (int dn = -half; dn <= half && peak; dn++) {
				int nn = n + dn;
				bool mirrored = false;
				if (nn < 0) {
					nn += theta_bins_;
					mirrored = true;
				} else if (nn >= theta_bins_) {
					nn -= theta_bins_;
					mirrored = true;
				}
				const int *other_row = votes_.ptr<int>(nn);
				for (int dr = -half; dr <= half; dr++) {
					int rr = r + dr;
					if (rr < 0 || rr >= rho_bins_)
						continue;
					if (mirrored)
						rr = rho_bins_ - 1 - rr;
					const long other = static_cast<long>(nn) * rho_bins_ + rr;
					if (other == self)
						continue;
					const int w = other_row[rr];
					if (w > v || (w == v && other < self)) {
						peak = false;
						break;
					}
				}
			}
			if (peak)
				peaks.emplace_back(n, r);
		}
	}

	std::vector<PolarLine> lines;
	lines.reserve(peaks.size());
	for (const auto &[n, r] : peaks)
		lines.push_back({rho_of_column(r), theta_of_row(n), votes_.at<int>(n, r)});
	std::stable_sort(lines.begin(), lines.end(),
			 [](const PolarLine &a, const PolarLine &b) { return a.votes > b.votes; });
	return lines;
}

PolarLine polar_line_of_segment(double x0_px, double y0_px, double x1_px, double y1_px)
{
	const double dx = x1_px - x0_px, dy = y1_px - y0_px;
	/* The normal (cos θ, sin θ) is perpendicular to the direction (dx, dy). */
	const double theta = dx == 0.0 && dy == 0.0 ? 0.0 : std::atan2(dx, -dy);
	PolarLine line = normalised(x0_px * std::cos(theta) + y0_px * std::sin(theta), theta);
	line.anchor_x_px = 0.5 * (x0_px + x1_px);
	line.anchor_y_px = 0.5 * (y0_px + y1_px);
	return line;
}

bool lines_match(const PolarLine &a, const PolarLine &b, double rho_tolerance_px,
		 double theta_tolerance_rad)
{
	/* θ apart, the shorter way round the half turn. */
	double dtheta = std::fabs(a.theta_rad - b.theta_rad);
	const bool across_wrap = dtheta > kPi / 2;
	if (across_wrap)
		dtheta = kPi - dtheta;
	if (dtheta > theta_tolerance_rad)
		return false;
	double rho_a = a.rho_px, rho_b = b.rho_px;
	if (b.has_anchor())
		rho_b = b.anchor_x_px * std::cos(a.theta_rad) + b.anchor_y_px * std::sin(a.theta_rad);
	else if (a.has_anchor())
		rho_a = a.anchor_x_px * std::cos(b.theta_rad) + a.anchor_y_px * std::sin(b.theta_rad);
	else if (across_wrap)
		rho_b = -rho_b;
	return std::fabs(rho_a - rho_b) <= rho_tolerance_px;
}

LineCounts count_lines(const std::vector<PolarLine> &detected, const std::vector<PolarLine> &truth,
		       double rho_tolerance_px, double theta_tolerance_rad)
{
	LineCounts c;
	c.detected = static_cast<int>(detected.size());
	for (const PolarLine &d : detected)
		if (std::any_of(truth.begin(), truth.end(), [&](const PolarLine &t) {
			    return lines_match(d, t, rho_tolerance_px, theta_tolerance_rad);
		    }))
			c.correct++;
	return c;
}

LineMeasure::LineMeasure(TruthLines truth, const LineDetectorOptions &options)
	: truth_(std::move(truth)), detector_(options)
{
}

std::vector<Column> LineMeasure::columns() const
{
	return {
		{"line_frames", "", {}},
		{"lines_detected_mean", "N̄_det", printf_format("%.1f")},
		{"lines_correct_mean", "N̄_cor", printf_format("%.1f")},
		{"line_measure_cpu_median_us", "", {}},
	};
}

void LineMeasure::begin_run(const RunInfo &info)
{
	(void)info;
	measured_ = 0;
	detected_sum_ = 0;
	correct_sum_ = 0;
	cpu_us_.clear();
}

void LineMeasure::observe(const FrameContext &frame, const ControllerOutput &output)
{
	if (output.probe || !frame.image)
		return;
	const double cpu0 = sim::thread_cpu_us();
	const std::vector<PolarLine> found = detector_.detect(*frame.image);
	const double theta_tolerance_rad = detector_.options().theta_step_deg * kPi / 180.0;
	const LineCounts c = count_lines(found, truth_ ? truth_() : std::vector<PolarLine>{},
					 detector_.options().rho_step_px, theta_tolerance_rad);
	cpu_us_.push_back(sim::thread_cpu_us() - cpu0);
	measured_++;
	detected_sum_ += c.detected;
	correct_sum_ += c.correct;
}

double LineMeasure::mean_detected() const
{
	return measured_ ? static_cast<double>(detected_sum_) / measured_ : std::nan("");
}

double LineMeasure::mean_correct() const
{
	return measured_ ? static_cast<double>(correct_sum_) / measured_ : std::nan("");
}

void LineMeasure::fill(ResultTable *table) const
{
	table->set("line_frames", measured_);
	table->set("lines_detected_mean", mean_detected());
	table->set("lines_correct_mean", mean_correct());
	std::vector<double> cpu = cpu_us_;
	if (!cpu.empty()) {
		std::nth_element(cpu.begin(), cpu.begin() + cpu.size() / 2, cpu.end());
		table->set("line_measure_cpu_median_us", cpu[cpu.size() / 2]);
	}
}

} /* namespace autoexposure::bench */
