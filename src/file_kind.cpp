/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "file_kind.h"

#include <sys/stat.h>

namespace autoexposure {

std::string non_regular_kind(const std::string &path)
{
	struct stat st;
	if (::stat(path.c_str(), &st) != 0 || S_ISREG(st.st_mode))
		return "";
	if (S_ISDIR(st.st_mode))
		return "a directory";
	if (S_ISFIFO(st.st_mode))
		return "a FIFO (named pipe)";
	if (S_ISCHR(st.st_mode))
		return "a character device";
	if (S_ISBLK(st.st_mode))
		return "a block device";
	if (S_ISSOCK(st.st_mode))
		return "a socket";
	return "a special file";
}

} /* namespace autoexposure */
