/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "tag_families.h"

#include <iterator>

namespace autoexposure::tags {

namespace {

const TagFamily kFamilies[] = {
	{{"tag36h11", "36h11: 587 codes, min. distance 11 (recommended)"}, tag36h11_create,
	 tag36h11_destroy},
	{{"tag36h10", "36h10: 2320 codes, min. distance 10"}, tag36h10_create, tag36h10_destroy},
	{{"tag25h9", "25h9: 35 codes, min. distance 9"}, tag25h9_create, tag25h9_destroy},
	{{"tag16h5", "16h5: 30 codes, min. distance 5"}, tag16h5_create, tag16h5_destroy},
	{{"tagCircle21h7", "Circle21h7: 38 codes, min. distance 7"}, tagCircle21h7_create,
	 tagCircle21h7_destroy},
	{{"tagCircle49h12", "Circle49h12: 65535 codes, min. distance 12"}, tagCircle49h12_create,
	 tagCircle49h12_destroy},
	{{"tagCustom48h12", "Custom48h12: 42211 codes, min. distance 12"}, tagCustom48h12_create,
	 tagCustom48h12_destroy},
	{{"tagStandard41h12", "Standard41h12: 2115 codes, min. distance 12"},
	 tagStandard41h12_create, tagStandard41h12_destroy},
	{{"tagStandard52h13", "Standard52h13: 48714 codes, min. distance 13"},
	 tagStandard52h13_create, tagStandard52h13_destroy},
};

} /* namespace */

const TagFamily *tag_family_table(std::size_t *count)
{
	*count = std::size(kFamilies);
	return kFamilies;
}

const TagFamily *find_tag_family(const std::string &name)
{
	for (const TagFamily &f : kFamilies)
		if (name == f.info.name)
			return &f;
	return nullptr;
}

const std::vector<TagFamilyInfo> &tag_families()
{
	static const std::vector<TagFamilyInfo> all = [] {
		std::vector<TagFamilyInfo> v;
		for (const TagFamily &f : kFamilies)
			v.push_back(f.info);
		return v;
	}();
	return all;
}

} /* namespace autoexposure::tags */
