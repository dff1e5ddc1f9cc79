/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

/* What the command-line tools share: exit codes and strict number parsing. */

#include <charconv>
#include <cmath>
#include <string>
#include <vector>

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

/** "a,b,c" as its items (empty items kept, so "a,,b" is caught by the item's parser). */
inline std::vector<std::string> split_list(const std::string &s)
{
	std::vector<std::string> items;
	std::size_t a = 0;
	while (a <= s.size()) {
		std::size_t b = s.find(',', a);
		if (b == std::string::npos)
			b = s.size();
		items.push_back(s.substr(a, b - a));
		a = b + 1;
	}
	return items;
}

/** A comma-separated list of numbers, each in [min, max]; false (and *out untouched) otherwise. */
inline bool parse_double_list(const std::string &s, double min, double max,
			      std::vector<double> *out)
{
	std::vector<double> v;
	for (const std::string &item : split_list(s)) {
		double d = 0.0;
		if (!parse_double(item, &d) || d < min || d > max)
			return false;
		v.push_back(d);
	}
	*out = v;
	return !v.empty();
}

} /* namespace autoexposure::cli */
