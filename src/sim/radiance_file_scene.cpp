/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/radiance_file_scene.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <mutex>

#include <sys/stat.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "autoexposure/sim/illumination_script.h"
#include "autoexposure/sim/radiance_statistics.h"

namespace autoexposure::sim {

namespace {

/* OpenCV 4.6 reads EXR only when asked to, and checks once, at the first read. */
void enable_openexr()
{
	static std::once_flag once;
	std::call_once(once, [] { setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 0); });
}

/* Negatives (lossy-codec ringing) and NaN become 0, +Inf the largest finite value. */
void clean_radiance(cv::Mat &bgr)
{
	float max_finite = 0.0f;
	bool has_inf = false;
	for (int y = 0; y < bgr.rows; y++) {
		float *p = bgr.ptr<float>(y);
		for (int i = 0; i < bgr.cols * 3; i++) {
			if (std::isnan(p[i]) || p[i] < 0.0f)
				p[i] = 0.0f;
			else if (std::isinf(p[i]))
				has_inf = true;
			else
				max_finite = std::max(max_finite, p[i]);
		}
	}
	if (!has_inf)
		return;
	for (int y = 0; y < bgr.rows; y++) {
		float *p = bgr.ptr<float>(y);
		for (int i = 0; i < bgr.cols * 3; i++)
			if (std::isinf(p[i]))
				p[i] = max_finite;
	}
}

/* The factor that brings the median luminance (log-mean if the median is 0) to mid grey. */
double mid_grey_factor(const cv::Mat &bgr)
{
	cv::Mat lum = luminance_rec709(bgr);
	double median = percentile(lum, 50.0);
	if (median > 0.0)
		return kMidGreyRadiance / median;

	double log_sum = 0.0;
	std::size_t n = 0;
	for (int y = 0; y < lum.rows; y++) {
		const float *p = lum.ptr<float>(y);
		for (int x = 0; x < lum.cols; x++) {
			if (p[x] > 0.0f) {
				log_sum += std::log(p[x]);
				n++;
			}
		}
	}
	return n ? kMidGreyRadiance / std::exp(log_sum / n) : 1.0;
}

} /* namespace */

RadianceFileScene::RadianceFileScene(std::string path, cv::Mat bgr, double normalisation)
	: path_(std::move(path)), bgr_(std::move(bgr)), normalisation_(normalisation)
{
}

std::unique_ptr<RadianceFileScene> RadianceFileScene::load(const std::string &path,
							   std::string *error)
{
	struct stat st;
	if (stat(path.c_str(), &st) != 0) {
		*error = "scene file \"" + path + "\": " + std::strerror(errno);
		return nullptr;
	}
	if (S_ISDIR(st.st_mode)) {
		*error = "scene file \"" + path + "\" is a directory";
		return nullptr;
	}

	enable_openexr();
	cv::Mat raw;
	try {
		raw = cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
	} catch (const cv::Exception &e) {
		*error = "scene file \"" + path + "\": " + e.what();
		return nullptr;
	}
	if (raw.empty()) {
		*error = "scene file \"" + path +
			 "\" could not be decoded as a radiance image (.exr, .hdr, .pfm)";
		return nullptr;
	}

	cv::Mat bgr;
	switch (raw.channels()) {
	case 1:
		cv::cvtColor(raw, bgr, cv::COLOR_GRAY2BGR);
		break;
	case 3:
		bgr = raw;
		break;
	case 4:
		cv::cvtColor(raw, bgr, cv::COLOR_BGRA2BGR);
		break;
	default:
		*error = "scene file \"" + path + "\" has " +
			 std::to_string(raw.channels()) + " channels (need 1, 3 or 4)";
		return nullptr;
	}
	/* Non-float images (a PNG, say) are taken as linear: the scale is normalised anyway. */
	bgr.convertTo(bgr, CV_32F);
	if (!bgr.isContinuous())
		bgr = bgr.clone();

	clean_radiance(bgr);
	const double factor = mid_grey_factor(bgr);
	bgr *= factor;
	return std::unique_ptr<RadianceFileScene>(new RadianceFileScene(path, std::move(bgr), factor));
}

std::string RadianceFileScene::description() const
{
	return path_ + " (" + std::to_string(bgr_.cols) + "x" + std::to_string(bgr_.rows) + ")";
}

SceneLayers RadianceFileScene::render(int width, int height) const
{
	return { { kLayerDaylight, resample_cover(bgr_, width, height) } };
}

cv::Mat resample_cover(const cv::Mat &src, int width, int height)
{
	CV_Assert(width > 0 && height > 0 && !src.empty());
	cv::Rect crop(0, 0, src.cols, src.rows);
	/* Compare aspects without rounding: src.cols / src.rows vs width / height. */
	if (static_cast<double>(src.cols) * height > static_cast<double>(width) * src.rows) {
		crop.width = std::max(1, static_cast<int>(std::lround(static_cast<double>(src.rows) * width / height)));
		crop.x = (src.cols - crop.width) / 2;
	} else {
		crop.height = std::max(1, static_cast<int>(std::lround(static_cast<double>(src.cols) * height / width)));
		crop.y = (src.rows - crop.height) / 2;
	}

	cv::Mat out;
	const bool shrinking = width <= crop.width && height <= crop.height;
	cv::resize(src(crop), out, cv::Size(width, height), 0, 0,
		   shrinking ? cv::INTER_AREA : cv::INTER_LINEAR);
	return out;
}

} /* namespace autoexposure::sim */
