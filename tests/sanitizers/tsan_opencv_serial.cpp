/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * Linked into the test programs of a -Db_sanitize=thread build only.
 * OpenCV's parallel_for_ hands row ranges to TBB's threads through TBB's
 * own task queues, which are not instrumented: TSan would report every loop
 * body against the caller. One OpenCV thread runs each loop inline instead;
 * the threads the plugin itself starts are still checked.
 */
#include <opencv2/core/utility.hpp>

namespace {
const bool serial = [] {
  cv::setNumThreads (1);
  return true;
}();
}  // namespace
