/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sweep_controller.h"

namespace autoexposure {

std::vector<int> full_scan_cells(const SettingGrid &grid)
{
	std::vector<int> cells;
	cells.reserve(static_cast<std::size_t>(grid.size()));
	full_scan_cells(grid, &cells);
	return cells;
}

void full_scan_cells(const SettingGrid &grid, std::vector<int> *cells)
{
	for (int f = 0; f < grid.focus_levels(); f++)
		for (int i = 0; i < grid.exposure_levels(); i++)
			cells->push_back(grid.cell(f % 2 ? grid.exposure_levels() - 1 - i : i, f));
}

void SweepController::next_round(std::vector<int> *cells)
{
	full_scan_cells(grid_, cells);
}

void SweepController::finish_round(const ProbeSchedule &round)
{
	const int best = best_cell(round);
	if (best < 0)
		return;
	estimate_ = grid_.cell_settings(best);
	best_histogram_ = round.measure(best)->histogram;
	best_entropy_ = round.measure(best)->entropy;
	/* At budget 1 the rounds go on, as in the paper. */
	watching_ = budget_limited();
}

bool SweepController::held_frame(const CellMeasure &m)
{
	if (!watching_ || !held_frames_moved(m, best_histogram_, best_entropy_))
		return false;
	watching_ = false;
	return true;
}

void SweepController::reset()
{
	best_histogram_.clear();
	best_entropy_ = 0.0;
	watching_ = false;
}

} /* namespace autoexposure */
