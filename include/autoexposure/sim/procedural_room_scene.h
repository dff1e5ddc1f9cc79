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
 * Depth (metres): a shallow set around the back wall at 2 m (sharp at focus
 * 0.5): the lamp and the table at 1.95 m, the floor from 2 m at the wall to
 * 1.95 m at the bottom of the view, the corridor and the view through the
 * window at 2.05 m — all within 1/78 dioptre of the wall, so focus 0.5 keeps
 * the room sharp (blur σ ≤ 0.33 px at 640 px wide, none at 320). lines() gives
 * the straight edges: window and door frames, the picture's frame and
 * grid, table, legs and the shadow under it, lamp, baseboard and floor
 * line, and the sun patch.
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
	cv::Mat depth(int width, int height) const override;
	LineSegments lines(int width, int height) const override;
};

} /* namespace autoexposure::sim */
