/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* The AprilTag families, with the library's constructors (internal). */
#pragma once

#include <string>

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h10.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagCustom48h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>
}

#include "autoexposure/tags/tag_detector.h"

namespace autoexposure::tags {

struct TagFamily {
	TagFamilyInfo info;
	apriltag_family_t *(*create)();
	void (*destroy)(apriltag_family_t *);
};

/** Every family, in tag_families()' order. */
const TagFamily *tag_family_table(std::size_t *count);

/** The family called @p name, or nullptr. */
const TagFamily *find_tag_family(const std::string &name);

} /* namespace autoexposure::tags */
