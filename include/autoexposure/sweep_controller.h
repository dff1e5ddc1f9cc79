/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include "autoexposure/grid_search_controller.h"

namespace autoexposure {

/**
 * Scan all settings (Nguyen & Jeon's method 4): every round probes every
 * cell of the exposure × focus grid (15 × 14 = 210 by default) and holds
 * the cell with the highest entropy of Sobel gradient for hold-frames
 * frames, then scans again. No memory between rounds.
 *
 * With a probe budget below 1 a scan takes 1/budget times as long (2100
 * frames at 0.1), so the sweep scans again only when it pays: after a
 * round it holds the best cell without probes (state Locked) while the
 * held frames look like that cell's (GridSearchController::
 * held_frames_moved()), and starts a new scan when they stop doing so.
 */
class SweepController : public GridSearchController
{
public:
	const char *name() const override { return "sweep"; }

protected:
	void next_round(std::vector<int> *cells) override;
	void finish_round(const ProbeSchedule &round) override;
	bool held_frame(const CellMeasure &m) override;
	void reset() override;
	bool keep_holding() const override { return watching_; }

private:
	std::vector<double> best_histogram_;
	double best_entropy_ = 0.0;
	bool watching_ = false;
};

/**
 * All cells of @p grid in scan order: focus level by focus level,
 * exposure running up and down in turn (a snake), so consecutive probes
 * differ by one level on one axis.
 */
std::vector<int> full_scan_cells(const SettingGrid &grid);
/** The same appended to @p cells. */
void full_scan_cells(const SettingGrid &grid, std::vector<int> *cells);

} /* namespace autoexposure */
