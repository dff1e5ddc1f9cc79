/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <vector>

#include <opencv2/core/mat.hpp>

#include "autoexposure/image_view.h"
#include "run_measure.h"

namespace autoexposure::bench {

/** Frame-to-frame tracking of one pair of frames. */
struct TrackedPair {
	int earlier_frame = 0; /**< the pair is this frame and the next one seen */
	int detected = 0; /**< corners found in the earlier frame */
	int tracked = 0;  /**< of them, followed by KLT into the later frame */
	int inliers = 0;  /**< of those, consistent with the RANSAC homography */
};

/**
 * Paper 002's visual-odometry measure (its Fig. 11a): corners of the earlier
 * frame followed into the later one by pyramidal KLT, then checked against
 * one homography by RANSAC, as a VO front end would before estimating
 * motion. A pan of the simulator is a pure translation of the view, so one
 * homography explains every correct track. OpenCV 4.6:
 *  - corners: cv::goodFeaturesToTrack, at most 3000 (no limit in practice
 *    at 640×480), quality level 0.01, minimum distance 8 px, 3×3 block,
 *    min-eigenvalue score;
 *  - KLT: cv::calcOpticalFlowPyrLK, 15×15 window, 3 pyramid levels, 30
 *    iterations or 0.01 px; a track counts if its status is set and it ends
 *    inside the frame;
 *  - check: cv::findHomography RANSAC, reprojection threshold 2 px, 2000
 *    iterations, confidence 0.995 (deterministic: OpenCV seeds its RNG per
 *    call); fewer than 4 tracks give no inliers.
 */
class FeatureTracker
{
public:
	static constexpr int kMaxCorners = 3000;
	static constexpr double kQuality = 0.01;
	static constexpr double kMinDistancePx = 8.0;
	static constexpr int kBlockSize = 3;
	static constexpr int kWindowPx = 15;
	static constexpr int kPyramidLevels = 3;
	static constexpr double kRansacThresholdPx = 2.0;

	/** Tracks from @p earlier to @p later, both GRAY8 of one size. */
	static TrackedPair track(const cv::Mat &earlier, const cv::Mat &later);
};

/**
 * Features tracked frame to frame and RANSAC survivors per run: mean and
 * sample standard deviation over the frame pairs of the run's converged part
 * (both frames at or after the converged frame), or of its final frames when
 * it never converged (column klt_window says which). Only while the camera
 * moves: a still camera's tracks say little about odometry, and tracking
 * costs about as much as the rest of a run.
 */
class TrackingMeasure : public RunMeasure
{
public:
	std::vector<Column> columns() const override;
	void begin_run(const RunInfo &info) override;
	void observe(const FrameContext &frame, const ControllerOutput &output) override;
	void end_run(const RunEnd &end) override;
	void fill(ResultTable *table) const override;

private:
	bool tracking_ = false; /**< this run moves */
	cv::Mat previous_; /**< the last frame seen, copied: views die with their frame */
	int previous_frame_ = -1;
	std::vector<TrackedPair> pairs_;
	int window_start_ = 0; /**< pairs whose earlier frame is at least this count */
	bool converged_ = false;
};

} /* namespace autoexposure::bench */
