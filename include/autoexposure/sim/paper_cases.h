/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "autoexposure/sim/frame_renderer.h"

namespace autoexposure::sim {

/**
 * One of the six test cases of Nguyen & Jeon (paper 000, §IV), as a
 * simulator scenario: the builtin room with its desk lamp, 100 frames.
 * The texts use the syntax of the matching hdrsimsrc properties.
 *   normal                    nothing changes
 *   pan-tilt                  the camera pans by ≈ 10° every 25 frames
 *                             (the paper pans only; there is no tilt)
 *   test-focus                a box moves from just in front of the wall
 *                             (1.9 m) to 1.1 m from the camera
 *   test-exposure             the desk lamp is on for 25 frames, off for 25, …
 *   pan-tilt+test-exposure    both
 *   test-focus+test-exposure  both
 */
struct PaperCase {
	std::string name;
	std::string description;
	std::string scene;        /**< SceneSource::open spec */
	std::string illumination; /**< IlluminationScript::parse text */
	std::string motion;       /**< MotionPath::parse text */
	std::string object;       /**< BoxScript::parse text (the moving box) */
	int frames = 100;
};

/** The six cases, in the paper's order. */
const std::vector<PaperCase> &paper_cases();

/** The case named @p name, or nullptr. */
const PaperCase *find_paper_case(const std::string &name);

/** The case names joined by ", ", for messages. */
std::string paper_case_names();

/**
 * Sets @p renderer's illumination, motion and box from @p c (the scene is
 * the renderer's: open c.scene to build it). False and *error when a text
 * does not parse.
 */
bool apply_paper_case(const PaperCase &c, FrameRenderer *renderer, std::string *error);

/**
 * A renderer for @p c at @p format: its scene opened and the case applied.
 * nullptr and *error on failure.
 */
std::unique_ptr<FrameRenderer> make_paper_case_renderer(const PaperCase &c,
							const FrameFormat &format,
							std::string *error);

} /* namespace autoexposure::sim */
