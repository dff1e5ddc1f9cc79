/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/radiance_file_scene.h"

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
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

/* Little-endian integers of an OpenEXR header. */
std::uint64_t read_le(const std::string &b, std::size_t at, int bytes)
{
	std::uint64_t v = 0;
	for (int i = bytes - 1; i >= 0; i--)
		v = v << 8 | static_cast<unsigned char>(b[at + i]);
	return v;
}

/*
 * Why an OpenEXR file OpenCV could not decode is short, from its header:
 * where the file ends against where its header, offset table or last
 * line block ends. Empty when it looks whole (or is tiled or multi-part,
 * not checked).
 */
std::string exr_truncation(const std::string &b)
{
	const std::string size = std::to_string(b.size()) + " bytes";
	std::size_t at = 8;
	int compression = -1;
	std::int64_t y_min = 0, y_max = -1;
	for (;;) {
		const std::size_t name_end = b.find('\0', at);
		if (name_end == std::string::npos)
			return "it ends inside its header (" + size + ")";
		if (name_end == at) {
			at++;
			break;
		}
		const std::string name = b.substr(at, name_end - at);
		const std::size_t type_end = b.find('\0', name_end + 1);
		if (type_end == std::string::npos || type_end + 5 > b.size())
			return "it ends inside its header (" + size + ")";
		const std::uint64_t len = read_le(b, type_end + 1, 4);
		const std::size_t value = type_end + 5;
		if (len > b.size() - value)
			return "it ends inside its header's \"" + name + "\" (" + size + ")";
		if (name == "compression" && len == 1)
			compression = static_cast<unsigned char>(b[value]);
		if (name == "dataWindow" && len == 16) {
			y_min = static_cast<std::int32_t>(read_le(b, value + 4, 4));
			y_max = static_cast<std::int32_t>(read_le(b, value + 12, 4));
		}
		at = value + len;
	}
	const std::uint32_t flags = static_cast<std::uint32_t>(read_le(b, 4, 4));
	if ((flags & 0x1A00) != 0 || compression < 0 || compression > 9 || y_max < y_min)
		return "";
	/* Scan lines per chunk of each compression (none, RLE, ZIPS, ZIP, PIZ,
	 * PXR24, B44, B44A, DWAA, DWAB). */
	static const int kLines[] = { 1, 1, 1, 16, 32, 16, 32, 32, 32, 256 };
	const std::uint64_t chunks = (static_cast<std::uint64_t>(y_max - y_min) + kLines[compression]) /
				     kLines[compression];
	if (chunks > (b.size() - at) / 8)
		return size + ", but its header and offset table of " + std::to_string(chunks) +
		       " line blocks need " + std::to_string(at + 8 * chunks);
	for (std::uint64_t k = 0; k < chunks; k++) {
		const std::uint64_t offset = read_le(b, at + 8 * k, 8);
		if (offset > b.size() || b.size() - offset < 8 ||
		    read_le(b, offset + 4, 4) > b.size() - offset - 8)
			return size + ", but its line block " + std::to_string(k + 1) + " of " +
			       std::to_string(chunks) + " lies beyond that";
	}
	return "";
}

/*
 * Why OpenCV could not decode @p path, which it says only on stderr: an
 * empty file, a truncated OpenEXR or PFM (the size against the header's),
 * or no format OpenCV knows. Empty when none of these.
 */
std::string undecodable_reason(const std::string &path)
{
	std::ifstream in(path, std::ios::binary);
	const std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
	if (b.empty())
		return "the file is empty";
	if (b.size() >= 8 && b.compare(0, 4, "\x76\x2f\x31\x01") == 0) {
		const std::string why = exr_truncation(b);
		return why.empty() ? "" : "a truncated OpenEXR file: " + why;
	}
	int w = 0, h = 0;
	char kind = 0;
	int header = 0;
	if (std::sscanf(b.c_str(), "P%c %d %d %*s%n", &kind, &w, &h, &header) == 3 && header > 0 &&
	    (kind == 'F' || kind == 'f') && w > 0 && h > 0 && w <= (1 << 20) && h <= (1 << 20)) {
		const std::uint64_t need = static_cast<std::uint64_t>(header) + 1 +
					   std::uint64_t(4) * w * h * (kind == 'F' ? 3 : 1);
		if (b.size() < need)
			return "a truncated PFM file: " + std::to_string(b.size()) + " bytes, but a " +
			       std::to_string(w) + "x" + std::to_string(h) + " image needs " +
			       std::to_string(need);
		return "";
	}
	if (!cv::haveImageReader(path))
		return "no image format OpenCV reads starts like this file";
	return "";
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
		const std::string why = undecodable_reason(path);
		*error = "scene file \"" + path +
			 "\" could not be decoded as a radiance image (.exr, .hdr, .pfm)" +
			 (why.empty() ? "" : ": " + why);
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
		const std::string why = undecodable_reason(spec);
		*error = what + " could not be decoded (.exr, .pfm, .tiff in metres; 16-bit .png in mm)" +
			 (why.empty() ? "" : ": " + why);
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
