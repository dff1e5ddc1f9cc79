/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>

/* A closed-loop test's scene: a name and a file under AE_SHARED_DATA. */
struct Scene {
	const char *name;
	const char *relative_path; /* under AE_SHARED_DATA; nullptr: builtin:default */
};

/* The scene spec for @p s, or "" with the reason in *why when its data is absent. */
inline std::string scene_spec(const Scene &s, std::string *why)
{
	if (!s.relative_path)
		return "builtin:default";
	const char *data = std::getenv("AE_SHARED_DATA");
	if (!data) {
		*why = "AE_SHARED_DATA is not set: no real HDR scenes";
		return "";
	}
	const std::string path = std::string(data) + "/" + s.relative_path;
	if (FILE *f = std::fopen(path.c_str(), "rb")) {
		std::fclose(f);
		return path;
	}
	*why = path + " is absent (the shared data folder is not beside the project)";
	return "";
}
