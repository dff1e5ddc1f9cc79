/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <string>

#include "autoexposure/sim/target_script.h"

namespace autoexposure::tags {

/**
 * The cells of tag @p id of @p family (tag36h11, tag25h9, tag16h5,
 * tagStandard41h12) exactly as the AprilTag library draws it, white ring
 * included, for the simulator's target. The library is the only source of
 * truth for the bit patterns. False and *error for an unknown family or id.
 */
bool apriltag_pattern(const std::string &family, int id, sim::TargetPattern *out,
		      std::string *error);

} /* namespace autoexposure::tags */
