/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/scene_source.h"

#include "autoexposure/sim/exposure_stack.h"
#include "autoexposure/sim/procedural_room_scene.h"
#include "autoexposure/sim/radiance_file_scene.h"

namespace autoexposure::sim {

std::unique_ptr<SceneSource> SceneSource::open(const std::string &spec, std::string *error,
					       const SceneOptions &options)
{
	static const std::string builtin = "builtin:";
	static const std::string stack = "stack:";
	static const std::string stack_seq = "stack-seq:";

	const bool file = !spec.empty() && spec.compare(0, builtin.size(), builtin) != 0 &&
			  spec.compare(0, stack.size(), stack) != 0 &&
			  spec.compare(0, stack_seq.size(), stack_seq) != 0;
	if (!options.depth.empty() && !file) {
		*error = "a scene depth (\"" + options.depth +
			 "\") applies only to radiance-file scenes; builtin scenes carry their own";
		return nullptr;
	}
	if (spec.empty() || spec == builtin + "default")
		return std::make_unique<ProceduralRoomScene>();
	if (spec.compare(0, builtin.size(), builtin) == 0) {
		*error = "unknown scene \"" + spec + "\" (builtin scenes: builtin:default)";
		return nullptr;
	}
	if (spec.compare(0, stack.size(), stack) == 0)
		return StackScene::open(spec.substr(stack.size()), false, options, error);
	if (spec.compare(0, stack_seq.size(), stack_seq) == 0)
		return StackScene::open(spec.substr(stack_seq.size()), true, options, error);
	std::unique_ptr<RadianceFileScene> scene = RadianceFileScene::load(spec, error);
	if (scene && !options.depth.empty() && !scene->set_depth(options.depth, error))
		return nullptr;
	return scene;
}

} /* namespace autoexposure::sim */
