/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/tags/apriltag_pattern.h"

#include <cstring>

#include <opencv2/core.hpp>

#include "tag_families.h"

namespace autoexposure::tags {

bool apriltag_pattern(const std::string &family, int id, sim::TargetPattern *out,
		      std::string *error)
{
	const TagFamily *f = find_tag_family(family);
	if (!f) {
		std::string names;
		for (const TagFamilyInfo &i : tag_families())
			names += (names.empty() ? "" : ", ") + std::string(i.name);
		*error = "unknown tag family \"" + family + "\" (" + names + ")";
		return false;
	}
	apriltag_family_t *fam = f->create();
	if (id < 0 || static_cast<unsigned>(id) >= fam->ncodes) {
		*error = family + " has ids 0.." + std::to_string(fam->ncodes - 1) + ", not " +
			 std::to_string(id);
		f->destroy(fam);
		return false;
	}
	image_u8_t *im = apriltag_to_image(fam, id);
	sim::TargetPattern p;
	p.cells.create(im->height, im->width, CV_8UC1);
	for (int y = 0; y < im->height; y++)
		std::memcpy(p.cells.ptr(y), im->buf + y * im->stride, im->width);
	/* The detector reports the outline at width_at_border cells across. */
	p.border_inset = (fam->total_width - fam->width_at_border) / (2.0 * fam->total_width);
	image_u8_destroy(im);
	f->destroy(fam);
	*out = p;
	return true;
}

} /* namespace autoexposure::tags */
