/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* The AprilTag families the tags helpers know, by name (internal). */
#pragma once

#include <string>

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagStandard41h12.h>
}

namespace autoexposure::tags {

struct TagFamily {
	const char *name;
	apriltag_family_t *(*create)();
	void (*destroy)(apriltag_family_t *);
};

/** The family called @p name, or nullptr. */
inline const TagFamily *find_tag_family(const std::string &name)
{
	static const TagFamily kFamilies[] = {
		{"tag36h11", tag36h11_create, tag36h11_destroy},
		{"tag25h9", tag25h9_create, tag25h9_destroy},
		{"tag16h5", tag16h5_create, tag16h5_destroy},
		{"tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy},
	};
	for (const TagFamily &f : kFamilies)
		if (name == f.name)
			return &f;
	return nullptr;
}

} /* namespace autoexposure::tags */
