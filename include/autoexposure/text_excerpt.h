/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstddef>
#include <string>

namespace autoexposure {

/** How much of a user's text an error message quotes. */
constexpr std::size_t kExcerptBytes = 200;

/**
 * @p text, or its first @p max_bytes (never splitting a UTF-8 character)
 * and "… (N bytes)" when longer: what an error message quotes of an input
 * that may be a megabyte long.
 */
std::string text_excerpt(const std::string &text, std::size_t max_bytes = kExcerptBytes);

} /* namespace autoexposure */
