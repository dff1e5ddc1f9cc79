/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <memory>
#include <vector>

#include "autoexposure/controller.h"
#include "autoexposure/sim/closed_loop.h"
#include "feature_counts.h"
#include "result_table.h"

namespace autoexposure::bench {

/** What a measure knows about the run it observes. */
struct RunInfo {
	int frames = 0; /**< frames the run will have */
	bool camera_moves = false; /**< the view pans (MotionPath other than none) */
};

/** How a run ended, for measures that summarise its converged part. */
struct RunEnd {
	int frames = 0;           /**< frames the run had */
	int converged_frame = -1; /**< first frame of the converged part; −1 never */
	int final_frames = 10;    /**< the window of the final metric, when it never converged */
};

/**
 * Something ae-bench measures per run besides convergence and time
 * (feature counts now; tracked features, detections or lines later). It
 * declares its columns once, sees the oracle frame of each scene and
 * algorithm, every frame of each run while its image is valid, how the run
 * ended, and fills its cells of the run's row.
 */
class RunMeasure
{
public:
	virtual ~RunMeasure() = default;

	virtual std::vector<Column> columns() const = 0;
	/** The frame at the oracle setting, before the runs it is the oracle of. */
	virtual void oracle_frame(const ImageView &image) { (void)image; }
	virtual void begin_run(const RunInfo &info) { (void)info; }
	virtual void observe(const FrameContext &frame, const ControllerOutput &output)
	{
		(void)frame;
		(void)output;
	}
	/** After the run's last frame, before fill(). */
	virtual void end_run(const RunEnd &end) { (void)end; }
	/** Fills this measure's cells of the current row of @p table. */
	virtual void fill(ResultTable *table) const = 0;
};

/**
 * FAST, Shi-Tomasi and SIFT counts (FeatureCounter) as in the thesis'
 * Table 4.2: the mean over the last @p final_frames frames of a run, and on
 * the oracle frame for comparison.
 */
class FeatureMeasure : public RunMeasure
{
public:
	explicit FeatureMeasure(int final_frames) : final_frames_(final_frames) {}

	std::vector<Column> columns() const override;
	void oracle_frame(const ImageView &image) override;
	void begin_run(const RunInfo &info) override;
	void observe(const FrameContext &frame, const ControllerOutput &output) override;
	void fill(ResultTable *table) const override;

private:
	FeatureCounter counter_;
	int final_frames_;
	int run_frames_ = 0;
	int counted_ = 0;
	FeatureCounts run_sum_;
	FeatureCounts oracle_;
};

} /* namespace autoexposure::bench */
