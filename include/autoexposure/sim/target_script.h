/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <string>

#include <opencv2/core/mat.hpp>

namespace autoexposure::sim {

/** Where a planar target (an AprilTag) sits in one frame, in pixels. */
struct TargetPose {
	double centre_x = 0.0;
	double centre_y = 0.0;
	double side_px = 0.0;   /**< side of the whole pattern, white ring included */
	double angle_rad = 0.0; /**< in-plane rotation, counter-clockwise on screen */
};

/** The pattern a target shows: cells of a square grid, white ring included. */
struct TargetPattern {
	cv::Mat cells;             /**< CV_8UC1, 0 black … 255 white, square */
	double border_inset = 0.0; /**< where the detector's outline lies, fraction of the side in */
};

/**
 * A square target in front of the scene, lit by its own light (the layer
 * "target" of the illumination script), optionally approaching the camera.
 *
 * Syntax (like IlluminationScript):
 *   none
 *   tag[,family=tag36h11][,id=N][,x=X][,y=Y][,size=S][,from=S0][,start=K][,frames=N]
 *      [,angle=DEG][,irradiance=E][,black=RB][,white=RW]
 * x, y: centre in fractions of the frame (default 0.5, 0.5); size: side of the
 * pattern as a fraction of the frame height (default 0.25). With from=S0 the
 * target approaches: its side grows from S0 at frame K (default 0) to S at
 * frame K + N (default 100) as a camera closing in at constant speed sees it
 * (1/side falls linearly), then stays. irradiance: radiance of a perfect white
 * on the target, in scene units (the scenes' median is 0.18; default 0.25);
 * black/white: the pattern's reflectances (default 0.03 and 0.8).
 * Example (backlit approach): "tag,from=0.02,size=0.5,frames=300,irradiance=0.05".
 */
class TargetScript
{
public:
	/** No target. */
	TargetScript() = default;

	/** Parses @p text; on failure *script is untouched and *error says why. */
	static bool parse(const std::string &text, TargetScript *script, std::string *error);

	bool active() const { return active_; }
	const std::string &family() const { return family_; }
	int id() const { return id_; }
	double irradiance() const { return irradiance_; }
	double black() const { return black_; }
	double white() const { return white_; }

	/** The pose at @p frame in a @p width × @p height frame. */
	TargetPose pose(std::uint64_t frame, int width, int height) const;

	/**
	 * The corners of the pattern's square at @p frame, x1 y1 … x4 y4 in
	 * pixels ((0,0) the top-left corner of the frame). @p inset: fraction of
	 * the side inside the outline the square lies at (an AprilTag's black
	 * border: 1/total_width cells in). Order as AprilTag reports them:
	 * bottom-left, bottom-right, top-right, top-left (before rotation).
	 */
	void corners(std::uint64_t frame, int width, int height, double inset, double out[8]) const;

	bool operator==(const TargetScript &o) const;
	bool operator!=(const TargetScript &o) const { return !(*this == o); }

private:
	bool active_ = false;
	std::string family_ = "tag36h11";
	int id_ = 0;
	double x_ = 0.5;
	double y_ = 0.5;
	double size_ = 0.25;
	double from_ = -1.0; /**< < 0: no approach */
	double start_ = 0.0;
	double frames_ = 100.0;
	double angle_deg_ = 0.0;
	double irradiance_ = 0.25;
	double black_ = 0.03;
	double white_ = 0.8;
};

} /* namespace autoexposure::sim */
