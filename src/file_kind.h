/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <string>

namespace autoexposure {

/*
 * What @p path is when it exists but is not a regular file: "a directory",
 * "a FIFO (named pipe)", "a character device", "a block device", "a socket"
 * or "a special file"; empty for a regular file (symbolic links followed) and for a path stat()
 * cannot see, whose open then says why. Asked before opening: a FIFO's open
 * blocks until a writer comes, and a directory opens as an empty file.
 */
std::string non_regular_kind(const std::string &path);

} /* namespace autoexposure */
