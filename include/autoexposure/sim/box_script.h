/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <string>

#include "autoexposure/sim/scene_lines.h"

namespace autoexposure::sim {

/** Where the box sits in one frame. */
struct BoxPose {
	double centre_x = 0.0; /**< pixels, pixel centres at integers */
	double centre_y = 0.0;
	double side_px = 0.0;  /**< side of the square face */
	double depth_m = 0.0;  /**< distance from the camera */
};

/**
 * A box in front of the scene moving towards the camera (the paper's
 * test-focus object): a light square face with a dark square in its middle,
 * so its eight edges are straight and of high contrast. It has its own
 * depth and is defocused by it (defocus_blur.h's thin lens); its apparent
 * side is kFocalLengthFrameHeights · frame height · size / depth.
 *
 * Syntax (like IlluminationScript):
 *   none
 *   box[,x=X][,y=Y][,size=M][,from=Z0][,to=Z1][,start=K][,frames=N]
 *      [,irradiance=E][,lamp=EL][,white=RW][,black=RB]
 * x, y: centre in fractions of the frame (default 0.4, 0.62); size: side in
 * metres (default 0.3); the distance falls linearly from Z0 (default 1.9 m)
 * at frame K (default 0) to Z1 (default 1.1 m) at frame K + N (default 99),
 * then stays. The face's light is E (default 0.4, scene units) times the
 * illumination layer "daylight" plus EL (default 0.3) times the layer
 * "lamp"; white/black: the face's and the inner square's reflectances
 * (default 0.75 and 0.04).
 */
class BoxScript
{
public:
	/** No box. */
	BoxScript() = default;

	/** Parses @p text; on failure *script is untouched and *error says why. */
	static bool parse(const std::string &text, BoxScript *script, std::string *error);

	bool active() const { return active_; }
	double irradiance() const { return irradiance_; }
	double lamp_irradiance() const { return lamp_; }
	double white() const { return white_; }
	double black() const { return black_; }
	/** The inner dark square's side over the face's. */
	static constexpr double kInnerFraction = 0.5;

	double depth_m(std::uint64_t frame) const;
	/** The pose at @p frame in a @p width × @p height frame. */
	BoxPose pose(std::uint64_t frame, int width, int height) const;
	/** The eight edges (face, then inner square) at @p frame; none when inactive. */
	LineSegments edges(std::uint64_t frame, int width, int height) const;

	bool operator==(const BoxScript &o) const;
	bool operator!=(const BoxScript &o) const { return !(*this == o); }

private:
	bool active_ = false;
	double x_ = 0.4;
	double y_ = 0.62;
	double size_m_ = 0.3;
	double from_m_ = 1.9;
	double to_m_ = 1.1;
	double start_ = 0.0;
	double frames_ = 99.0;
	double irradiance_ = 0.4;
	double lamp_ = 0.3;
	double white_ = 0.75;
	double black_ = 0.04;
};

} /* namespace autoexposure::sim */
