/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/text_excerpt.h"

namespace autoexposure {

std::string text_excerpt(const std::string &text, std::size_t max_bytes)
{
	if (text.size() <= max_bytes)
		return text;
	/* Back off continuation bytes (10xxxxxx), at most a character's three,
	 * so a character is never cut. */
	std::size_t cut = max_bytes;
	for (int i = 0; i < 3 && cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80; i++)
		cut--;
	return text.substr(0, cut) + "… (" + std::to_string(text.size()) + " bytes)";
}

} /* namespace autoexposure */
