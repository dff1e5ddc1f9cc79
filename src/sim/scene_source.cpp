/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/scene_source.h"

#include "autoexposure/sim/procedural_room_scene.h"
#include "autoexposure/sim/radiance_file_scene.h"

namespace autoexposure::sim {

std::unique_ptr<SceneSource> SceneSource::open(const std::string &spec, std::string *error)
{
	static const std::string builtin = "builtin:";

	if (spec.empty() || spec == builtin + "default")
		return std::make_unique<ProceduralRoomScene>();
	if (spec.compare(0, builtin.size(), builtin) == 0) {
		*error = "unknown scene \"" + spec + "\" (builtin scenes: builtin:default)";
		return nullptr;
	}
	return RadianceFileScene::load(spec, error);
}

} /* namespace autoexposure::sim */
