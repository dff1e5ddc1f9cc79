/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

/* What the command-line tools share: exit codes and strict number parsing. */

#include <charconv>
#include <cmath>
#include <string>

namespace autoexposure::cli {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

/** The whole of @p s as a finite number (an optional leading '+'); false otherwise. */
inline bool parse_double(const std::string &s, double *v)
{
	const char *b = s.data(), *e = b + s.size();
	if (b != e && *b == '+')
		b++;
	auto r = std::from_chars(b, e, *v);
	return r.ec == std::errc() && r.ptr == e && std::isfinite(*v);
}

/** The whole of @p s as an int; false otherwise. */
inline bool parse_int(const std::string &s, int *v)
{
	auto r = std::from_chars(s.data(), s.data() + s.size(), *v);
	return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

} /* namespace autoexposure::cli */
