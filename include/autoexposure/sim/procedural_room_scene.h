/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <string>

#include "autoexposure/sim/scene_source.h"

namespace autoexposure::sim {

/**
 * builtin:default, a scene needing no files: a dim room with textured walls
 * and a plank floor, a door open onto a dark corridor, a table, a
 * checkerboard print, a window onto a bright sky with a sun patch on the
 * floor (layer "daylight"), and a table lamp — a very bright bulb under a
 * glowing shade and the pool of light it casts (layer "lamp"). Over 14 stops
 * between the 1st and 99th percentile of luminance; median ≈ mid grey.
 *
 * Coordinates are in units of the frame height, centred horizontally, so a
 * wider frame shows more of the room instead of stretching it, and every
 * size shows the same room.
 */
class ProceduralRoomScene : public SceneSource
{
public:
	std::string description() const override { return "builtin:default"; }
	SceneLayers render(int width, int height) const override;
};

} /* namespace autoexposure::sim */
