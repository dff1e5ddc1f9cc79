/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include "autoexposure/grid_search_controller.h"

namespace autoexposure {

/**
 * Scan all settings (Nguyen & Jeon's method 4): every round probes every
 * cell of the exposure × focus grid (15 × 14 = 210 by default) and holds
 * the cell with the highest entropy of Sobel gradient for hold-frames
 * frames, then scans again. No memory between rounds.
 */
class SweepController : public GridSearchController
{
public:
	const char *name() const override { return "sweep"; }

protected:
	std::vector<int> next_round() override;
	void finish_round(const ProbeSchedule &round) override;
};

/**
 * All cells of @p grid in scan order: focus level by focus level,
 * exposure running up and down in turn (a snake), so consecutive probes
 * differ by one level on one axis.
 */
std::vector<int> full_scan_cells(const SettingGrid &grid);

} /* namespace autoexposure */
