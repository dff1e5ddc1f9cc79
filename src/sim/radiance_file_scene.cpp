/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/radiance_file_scene.h"

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <mutex>

#include <sys/stat.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "autoexposure/sim/defocus_blur.h"
#include "autoexposure/sim/illumination_script.h"
#include "autoexposure/sim/radiance_statistics.h"
#include "file_kind.h"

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
	/* Before imread: a FIFO would block it until a writer comes. */
	const std::string kind = non_regular_kind(path);
	if (!kind.empty()) {
		*error = "scene file \"" + path + "\" is " + kind + ", not a regular file";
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

bool RadianceFileScene::set_depth(const std::string &spec, std::string *error)
{
	/* A number is a distance; anything else is a file. from_chars, not
	 * strtod: "2.5" is a number whatever setlocale() chose. */
	const char *begin = spec.data(), *end = begin + spec.size();
	while (begin < end && std::isspace(static_cast<unsigned char>(*begin)))
		begin++;
	if (end - begin > 1 && *begin == '+' && begin[1] != '-')
		begin++;
	double metres = 0.0;
	const auto number = std::from_chars(begin, end, metres);
	if (begin != end && number.ptr == end) {
		if (number.ec != std::errc() || !std::isfinite(metres) || metres <= 0.0) {
			*error = "scene depth \"" + spec + "\" must be a distance in metres > 0 or a depth image";
			return false;
		}
		depth_m_ = metres;
		dioptres_.release();
		return true;
	}

	const std::string what = "depth image \"" + spec + "\"";
	struct stat st;
	if (stat(spec.c_str(), &st) != 0) {
		*error = what + ": " + std::strerror(errno);
		return false;
	}
	const std::string kind = non_regular_kind(spec);
	if (!kind.empty()) {
		*error = what + " is " + kind + ", not a regular file";
		return false;
	}
	enable_openexr();
	cv::Mat raw;
	try {
		raw = cv::imread(spec, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
	} catch (const cv::Exception &e) {
		*error = what + ": " + e.what();
		return false;
	}
	if (raw.empty()) {
		*error = what + " could not be decoded (.exr, .pfm, .tiff in metres; 16-bit .png in mm)";
		return false;
	}
	if (raw.cols != bgr_.cols || raw.rows != bgr_.rows) {
		*error = what + " is " + std::to_string(raw.cols) + "x" + std::to_string(raw.rows) +
			 " but the scene is " + std::to_string(bgr_.cols) + "x" + std::to_string(bgr_.rows);
		return false;
	}
	double to_metres = 1.0;
	if (raw.depth() == CV_16U)
		to_metres = 1e-3;
	else if (raw.depth() != CV_32F && raw.depth() != CV_64F) {
		*error = what + ": 8-bit depth is ambiguous; give metres as float or millimetres as 16-bit";
		return false;
	}
	cv::Mat metres_map;
	raw.convertTo(metres_map, CV_32F, to_metres);
	cv::Mat dioptres(metres_map.size(), CV_32FC1);
	std::size_t bad = 0;
	for (int y = 0; y < metres_map.rows; y++) {
		const float *z = metres_map.ptr<float>(y);
		float *d = dioptres.ptr<float>(y);
		for (int x = 0; x < metres_map.cols; x++) {
			if (std::isnan(z[x]) || z[x] <= 0.0f)
				bad++;
			/* +Inf → 0 dioptres; under 1 mm (1/z may be +Inf) → 1 mm. */
			d[x] = z[x] > 0.0f ? std::min(1.0f / z[x], static_cast<float>(kMaxDioptres)) : 0.0f;
		}
	}
	if (bad) {
		*error = what + " has " + std::to_string(bad) +
			 " pixels that are not a distance > 0 (zero, negative or NaN)";
		return false;
	}
	depth_m_ = 0.0;
	dioptres_ = dioptres;
	return true;
}

cv::Mat RadianceFileScene::depth(int width, int height) const
{
	/* Not below 1 mm: 1e-50 m as a float is 0, which reads as far away. */
	if (depth_m_ > 0.0)
		return cv::Mat(height, width, CV_32FC1,
			       cv::Scalar(std::max(depth_m_, 1.0 / kMaxDioptres)));
	if (dioptres_.empty())
		return cv::Mat();
	/* Resampled in dioptres, the quantity the blur is linear in. */
	cv::Mat d = resample_cover(dioptres_, width, height);
	cv::Mat z(d.size(), CV_32FC1);
	for (int y = 0; y < d.rows; y++) {
		const float *dp = d.ptr<float>(y);
		float *zp = z.ptr<float>(y);
		for (int x = 0; x < d.cols; x++)
			zp[x] = dp[x] > 0.0f ? 1.0f / dp[x] : std::numeric_limits<float>::infinity();
	}
	return z;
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
