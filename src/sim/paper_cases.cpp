/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/paper_cases.h"

#include "autoexposure/sim/box_script.h"
#include "autoexposure/sim/illumination_script.h"
#include "autoexposure/sim/motion_path.h"
#include "autoexposure/sim/scene_source.h"

namespace autoexposure::sim {

namespace {

constexpr const char *kRoom = "builtin:default";
/* The desk lamp on for 25 frames, off for 25, twice in 100 frames. */
constexpr const char *kLampSwitched = "square,layer=lamp,period=50";
/* A 10° pan every 25 frames: 0°, 10°, 20°, 30° over the case's 100 frames. */
constexpr const char *kPans = "pan,deg=10,every=25,width=1.6";
/* A 0.3 m box from just in front of the wall to 1.1 m over the 100 frames. */
constexpr const char *kApproachingBox = "box,x=0.4,y=0.62,size=0.3,from=1.9,to=1.1,frames=99";

} /* namespace */

const std::vector<PaperCase> &paper_cases()
{
	static const std::vector<PaperCase> cases = {
		{ "normal", "the room, nothing changes", kRoom, "constant", "none", "none" },
		{ "pan-tilt", "the camera pans by 10 degrees every 25 frames", kRoom, "constant",
		  kPans, "none" },
		{ "test-focus", "a box approaches from 1.9 m to 1.1 m", kRoom, "constant", "none",
		  kApproachingBox },
		{ "test-exposure", "the desk lamp is switched on and off every 25 frames", kRoom,
		  kLampSwitched, "none", "none" },
		{ "pan-tilt+test-exposure", "pans and the lamp switched", kRoom, kLampSwitched,
		  kPans, "none" },
		{ "test-focus+test-exposure", "the approaching box and the lamp switched", kRoom,
		  kLampSwitched, "none", kApproachingBox },
	};
	return cases;
}

const PaperCase *find_paper_case(const std::string &name)
{
	for (const PaperCase &c : paper_cases())
		if (c.name == name)
			return &c;
	return nullptr;
}

std::string paper_case_names()
{
	std::string names;
	for (const PaperCase &c : paper_cases())
		names += (names.empty() ? "" : ", ") + c.name;
	return names;
}

bool apply_paper_case(const PaperCase &c, FrameRenderer *renderer, std::string *error)
{
	IlluminationScript illumination;
	MotionPath motion;
	BoxScript box;
	if (!IlluminationScript::parse(c.illumination, &illumination, error) ||
	    !MotionPath::parse(c.motion, &motion, error) || !BoxScript::parse(c.object, &box, error)) {
		*error = "case " + c.name + ": " + *error;
		return false;
	}
	renderer->set_illumination(illumination);
	renderer->set_motion(motion);
	renderer->set_box(box);
	return true;
}

std::unique_ptr<FrameRenderer> make_paper_case_renderer(const PaperCase &c,
							const FrameFormat &format,
							std::string *error)
{
	std::shared_ptr<const SceneSource> scene = SceneSource::open(c.scene, error);
	if (!scene)
		return nullptr;
	auto renderer = std::make_unique<FrameRenderer>(scene);
	renderer->set_format(format);
	if (!apply_paper_case(c, renderer.get(), error))
		return nullptr;
	return renderer;
}

} /* namespace autoexposure::sim */
