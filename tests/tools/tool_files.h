/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Files for the tools' tests: a fresh temporary folder, a whole file as text. */
#pragma once

#include <gtest/gtest.h>

#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace tool_test {

/** The text of @p path; empty when it cannot be read. */
inline std::string read_file(const std::string &path)
{
	std::ifstream f(path);
	std::stringstream s;
	s << f.rdbuf();
	return s.str();
}

/** A new folder under gtest's temporary folder (TMPDIR, else /tmp), named @p prefix + 6
 * characters, as an absolute path; "" on failure. */
inline std::string temp_dir(const std::string &prefix)
{
	std::string tmpl = ::testing::TempDir() + prefix + "XXXXXX";
	std::vector<char> buf(tmpl.begin(), tmpl.end());
	buf.push_back('\0');
	const char *dir = ::mkdtemp(buf.data());
	return dir ? std::filesystem::absolute(dir).string() : std::string();
}

} /* namespace tool_test */
