/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "feature_tracking.h"

#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace autoexposure::bench {

namespace {

constexpr int kMinHomographyPoints = 4;

struct Stats {
	double mean = std::nan("");
	double sd = std::nan(""); /**< sample standard deviation; NaN below two values */
};

template <typename Get> Stats stats_of(const std::vector<TrackedPair> &pairs, int start, Get get)
{
	std::vector<double> v;
	for (const TrackedPair &p : pairs)
		if (p.earlier_frame >= start)
			v.push_back(get(p));
	Stats s;
	if (v.empty())
		return s;
	double sum = 0.0;
	for (double x : v)
		sum += x;
	s.mean = sum / v.size();
	if (v.size() < 2)
		return s;
	double ss = 0.0;
	for (double x : v)
		ss += (x - s.mean) * (x - s.mean);
	s.sd = std::sqrt(ss / (v.size() - 1));
	return s;
}

} /* namespace */

TrackedPair FeatureTracker::track(const cv::Mat &earlier, const cv::Mat &later)
{
	TrackedPair r;
	std::vector<cv::Point2f> from;
	cv::goodFeaturesToTrack(earlier, from, kMaxCorners, kQuality, kMinDistancePx, cv::noArray(),
				kBlockSize, false);
	r.detected = static_cast<int>(from.size());
	if (from.empty())
		return r;

	std::vector<cv::Point2f> to;
	std::vector<unsigned char> status;
	std::vector<float> error;
	cv::calcOpticalFlowPyrLK(earlier, later, from, to, status, error,
				 cv::Size(kWindowPx, kWindowPx), kPyramidLevels,
				 cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
						  30, 0.01));
	const cv::Rect2f inside(0.0f, 0.0f, static_cast<float>(later.cols),
				static_cast<float>(later.rows));
	std::vector<cv::Point2f> a, b;
	for (std::size_t i = 0; i < from.size(); i++)
		if (status[i] && inside.contains(to[i])) {
			a.push_back(from[i]);
			b.push_back(to[i]);
		}
	r.tracked = static_cast<int>(a.size());
	if (r.tracked < kMinHomographyPoints)
		return r;

	std::vector<unsigned char> inlier;
	const cv::Mat h = cv::findHomography(a, b, cv::RANSAC, kRansacThresholdPx, inlier, 2000,
					     0.995);
	if (!h.empty())
		r.inliers = cv::countNonZero(inlier);
	return r;
}

std::vector<Column> TrackingMeasure::columns() const
{
	const auto whole = printf_format("%.0f");
	return {
		{"klt_tracked_mean", "KLT tracked", whole},
		{"klt_tracked_sd", "", {}},
		{"klt_inliers_mean", "RANSAC inliers", whole},
		{"klt_inliers_sd", "inliers sd", whole},
		{"klt_pairs", "", {}},
		{"klt_window", "", {}},
	};
}

void TrackingMeasure::begin_run(const RunInfo &info)
{
	tracking_ = info.camera_moves;
	previous_.release();
	previous_frame_ = -1;
	pairs_.clear();
	window_start_ = 0;
	converged_ = false;
}

void TrackingMeasure::observe(const FrameContext &frame, const ControllerOutput &output)
{
	(void)output;
	if (!tracking_)
		return;
	if (!frame.image || frame.image->format != PixelFormat::Gray8 || !frame.image->valid()) {
		previous_.release();
		return;
	}
	const ImageView &image = *frame.image;
	const cv::Mat gray(image.height, image.width, CV_8UC1, const_cast<std::uint8_t *>(image.data),
			   static_cast<std::size_t>(image.stride_bytes));
	if (!previous_.empty() && previous_.size() == gray.size()) {
		TrackedPair p = FeatureTracker::track(previous_, gray);
		p.earlier_frame = previous_frame_;
		pairs_.push_back(p);
	}
	gray.copyTo(previous_);
	previous_frame_ = static_cast<int>(frame.frame);
}

void TrackingMeasure::end_run(const RunEnd &end)
{
	converged_ = end.converged_frame >= 0;
	window_start_ = converged_ ? end.converged_frame : end.frames - end.final_frames;
}

void TrackingMeasure::fill(ResultTable *table) const
{
	if (!tracking_) {
		table->set("klt_window", "still");
		return;
	}
	const Stats tracked = stats_of(pairs_, window_start_, [](const TrackedPair &p) {
		return static_cast<double>(p.tracked);
	});
	const Stats inliers = stats_of(pairs_, window_start_, [](const TrackedPair &p) {
		return static_cast<double>(p.inliers);
	});
	int pairs = 0;
	for (const TrackedPair &p : pairs_)
		pairs += p.earlier_frame >= window_start_;
	table->set("klt_tracked_mean", tracked.mean);
	table->set("klt_tracked_sd", tracked.sd);
	table->set("klt_inliers_mean", inliers.mean);
	table->set("klt_inliers_sd", inliers.sd);
	table->set("klt_pairs", pairs);
	table->set("klt_window", converged_ ? "converged" : "final");
}

} /* namespace autoexposure::bench */
