/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/exposure_stack.h"

#include <algorithm>
#include <cerrno>
#include <clocale>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>

#include <dirent.h>
#include <sys/stat.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "autoexposure/sim/frame_renderer.h"
#include "autoexposure/sim/illumination_script.h"
#include "autoexposure/sim/radiance_file_scene.h"
#include "autoexposure/sim/sensor_model.h"
#include "file_kind.h"

namespace autoexposure::sim {

namespace {

bool is_directory(const std::string &path)
{
	struct stat st;
	return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

std::string join(const std::string &dir, const std::string &name)
{
	if (dir.empty() || dir.back() == '/')
		return dir + name;
	return dir + "/" + name;
}

/* Entries of @p dir other than . and ..; false when it cannot be read. */
bool list_dir(const std::string &dir, std::vector<std::string> *names)
{
	DIR *d = ::opendir(dir.c_str());
	if (!d)
		return false;
	while (const dirent *e = ::readdir(d)) {
		const std::string n = e->d_name;
		if (n != "." && n != "..")
			names->push_back(n);
	}
	::closedir(d);
	std::sort(names->begin(), names->end());
	return true;
}

std::vector<std::string> tokens(const std::string &line)
{
	std::istringstream in(line);
	std::vector<std::string> out;
	std::string t;
	while (in >> t)
		out.push_back(t);
	return out;
}

/* A whole token as a finite number, whatever the locale. */
/* The element's property ranges (exposure ≤ 1e8 µs, gain ±100 dB), widened. */
constexpr double kMaxSeconds = 1e6;
constexpr double kMaxGainDb = 200.0;

bool to_number(const std::string &token, double *v)
{
	std::istringstream in(token);
	in.imbue(std::locale::classic());
	double d;
	if (!(in >> d) || !in.eof() || !std::isfinite(d))
		return false;
	*v = d;
	return true;
}

std::string number(double v)
{
	std::ostringstream s;
	s.imbue(std::locale::classic());
	s << std::setprecision(10) << v;
	return s.str();
}

/* OpenCV names a mosaic by the second row's second and third pixels. */
bool bayer_code(const std::string &pattern, int *code)
{
	static const std::map<std::string, int> codes = {
		{"RGGB", cv::COLOR_BayerBG2BGR},
		{"BGGR", cv::COLOR_BayerRG2BGR},
		{"GRBG", cv::COLOR_BayerGB2BGR},
		{"GBRG", cv::COLOR_BayerGR2BGR},
	};
	const auto it = codes.find(pattern);
	if (it == codes.end())
		return false;
	*code = it->second;
	return true;
}

cv::Mat to_luma(const StackImage &image)
{
	cv::Mat f;
	image.pixels.convertTo(f, CV_32F, 1.0 / image.max_code);
	if (f.channels() == 3)
		cv::cvtColor(f, f, cv::COLOR_BGR2GRAY);
	cv::min(f, 1.0, f);
	cv::max(f, 0.0, f);
	return f;
}

std::string size_text(const cv::Mat &m)
{
	return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

} /* namespace */

const char *stack_mode_name(StackMode mode)
{
	return mode == StackMode::Merge ? "merge" : "nearest";
}

ExposureSettings StackImage::settings() const
{
	ExposureSettings s;
	s.exposure_us = exposure_us;
	s.gain_db = gain_db;
	s.focus = 0.5;
	return s;
}

double StackImage::exposure_value_us() const
{
	return exposure_us * db_to_linear(gain_db);
}

bool ExposureStack::load(const std::string &dir, ExposureStack *out, std::string *error)
{
	if (!is_directory(dir)) {
		*error = dir + ": no such folder";
		return false;
	}
	const std::string list = join(dir, kListName);
	/* Before opening: a FIFO would block the open until a writer comes. */
	const std::string list_kind = non_regular_kind(list);
	if (!list_kind.empty()) {
		*error = list + ": is " + list_kind + ", not a regular file";
		return false;
	}
	std::ifstream in(list);
	if (!in) {
		const int err = errno;
		std::vector<std::string> names;
		list_dir(dir, &names);
		if (names.empty())
			*error = dir + ": empty folder (expected images and an " + kListName +
				 " with lines 'FILE SECONDS [GAIN_DB]')";
		else
			*error = list + ": cannot open (" + std::strerror(err) +
				 "); expected lines 'FILE SECONDS [GAIN_DB]'";
		return false;
	}
	std::ostringstream text;
	text << in.rdbuf();
	return parse(dir, text.str(), out, error);
}

bool ExposureStack::parse(const std::string &dir, const std::string &text, ExposureStack *out,
			  std::string *error)
{
	const std::string list = join(dir, kListName);
	ExposureStack stack;
	stack.dir = dir;
	int bits = 0;
	int bayer = -1;
	std::map<std::string, int> seen_file;
	std::istringstream in(text);
	std::string line;
	for (int line_no = 1; std::getline(in, line); line_no++) {
		const std::vector<std::string> t = tokens(line.substr(0, line.find('#')));
		if (t.empty())
			continue;
		const std::string where = list + ":" + std::to_string(line_no) + ": ";
		if (t[0] == "bits" && t.size() == 2) {
			double b = 0.0;
			if (!to_number(t[1], &b) || b != std::floor(b) || b < 1 || b > 16) {
				*error = where + "bits '" + t[1] + "' is not an integer 1..16";
				return false;
			}
			bits = static_cast<int>(b);
			continue;
		}
		if (t[0] == "bayer" && t.size() == 2) {
			if (!bayer_code(t[1], &bayer)) {
				*error = where + "unknown Bayer pattern '" + t[1] +
					 "' (RGGB, BGGR, GRBG or GBRG)";
				return false;
			}
			continue;
		}
		if (t.size() < 2 || t.size() > 3) {
			*error = where + "expected 'FILE SECONDS [GAIN_DB]', got '" + line + "'";
			return false;
		}
		StackImage image;
		image.file = t[0];
		image.line = line_no;
		double seconds = 0.0;
		if (!to_number(t[1], &seconds)) {
			*error = where + "exposure '" + t[1] + "' of " + image.file +
				 " is not a number of seconds";
			return false;
		}
		if (!(seconds > 0.0)) {
			*error = where + "exposure " + t[1] + " s of " + image.file +
				 " is not positive";
			return false;
		}
		/* Beyond these the exposure value overflows (found by fuzz_exposure_stack). */
		if (seconds > kMaxSeconds) {
			*error = where + "exposure " + t[1] + " s of " + image.file +
				 " is longer than " + number(kMaxSeconds) + " s";
			return false;
		}
		image.exposure_us = seconds * 1e6;
		if (t.size() == 3 && !to_number(t[2], &image.gain_db)) {
			*error = where + "gain '" + t[2] + "' of " + image.file +
				 " is not a number of dB";
			return false;
		}
		if (std::fabs(image.gain_db) > kMaxGainDb) {
			*error = where + "gain " + t[2] + " dB of " + image.file + " is outside ±" +
				 number(kMaxGainDb) + " dB";
			return false;
		}
		if (seen_file.count(image.file)) {
			*error = where + image.file + " is listed twice (also line " +
				 std::to_string(seen_file[image.file]) + ")";
			return false;
		}
		for (const StackImage &e : stack.images) {
			const double a = e.exposure_value_us(), b = image.exposure_value_us();
			if (std::fabs(a - b) <= 1e-4 * b) { /* 6.0206 dB is 2× to 2e-6 */
				*error = where + "exposure of " + image.file + " (" + t[1] + " s, " +
					 number(image.gain_db) + " dB) equals that of " + e.file +
					 " (line " + std::to_string(e.line) +
					 "): every image needs its own exposure";
				return false;
			}
		}
		seen_file[image.file] = line_no;
		stack.images.push_back(std::move(image));
	}
	if (stack.images.empty()) {
		*error = list + ": lists no images (expected lines 'FILE SECONDS [GAIN_DB]')";
		return false;
	}

	const StackImage *first = nullptr;
	for (StackImage &image : stack.images) {
		const std::string path = join(dir, image.file);
		const std::string listed = " (listed on line " + std::to_string(image.line) + ")";
		const std::string kind = non_regular_kind(path);
		if (!kind.empty()) {
			*error = path + ": is " + kind + ", not an image" + listed;
			return false;
		}
		if (!std::ifstream(path)) {
			*error = path + ": missing image" + listed + ": " + std::strerror(errno);
			return false;
		}
		cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
		if (m.empty()) {
			*error = path + ": unreadable image" + listed;
			return false;
		}
		if (m.depth() != CV_8U && m.depth() != CV_16U) {
			*error = path + ": unsupported sample type (8 or 16 bits only)" + listed;
			return false;
		}
		if (m.channels() == 4)
			cv::cvtColor(m, m, cv::COLOR_BGRA2BGR);
		if (m.channels() == 1 && bayer >= 0)
			cv::cvtColor(m, m, bayer);
		if (m.channels() != 1 && m.channels() != 3) {
			*error = path + ": " + std::to_string(m.channels()) +
				 " channels (1, 3 or 4 only)" + listed;
			return false;
		}
		image.pixels = m;
		image.max_code = m.depth() == CV_8U ? 255.0 : std::ldexp(1.0, bits ? bits : 16) - 1.0;
		if (!first) {
			first = &image;
		} else if (m.size() != first->pixels.size() ||
			   m.channels() != first->pixels.channels()) {
			*error = path + " is " + size_text(m) + " with " +
				 std::to_string(m.channels()) + " channel(s) but " + first->file +
				 " is " + size_text(first->pixels) + " with " +
				 std::to_string(first->pixels.channels()) +
				 " (a stack needs one size)";
			return false;
		}
	}
	std::stable_sort(stack.images.begin(), stack.images.end(),
			 [](const StackImage &a, const StackImage &b) {
				 return a.exposure_value_us() < b.exposure_value_us();
			 });
	*out = std::move(stack);
	return true;
}

const StackImage &ExposureStack::nearest(const ExposureSettings &settings) const
{
	const double want = std::log(std::max(exposure_value_us(settings), 1e-300));
	std::size_t best = 0;
	double best_distance = std::numeric_limits<double>::infinity();
	/* Ascending order and a strict comparison: a tie keeps the darker image. */
	for (std::size_t k = 0; k < images.size(); k++) {
		const double d = std::fabs(std::log(images[k].exposure_value_us()) - want);
		if (d < best_distance) {
			best_distance = d;
			best = k;
		}
	}
	return images[best];
}

std::vector<SweepImage> ExposureStack::sweep() const
{
	std::vector<SweepImage> out;
	for (const StackImage &image : images)
		out.push_back({to_luma(image), image.exposure_value_us()});
	return out;
}

bool load_stack_sequence(const std::string &dir, std::vector<ExposureStack> *out,
			 std::string *error)
{
	std::vector<std::string> names;
	if (!is_directory(dir) || !list_dir(dir, &names)) {
		*error = dir + ": no such folder";
		return false;
	}
	std::vector<std::pair<unsigned long, std::string>> numbered;
	for (const std::string &n : names)
		if (n.find_first_not_of("0123456789") == std::string::npos && n.size() < 10 &&
		    is_directory(join(dir, n)))
			numbered.emplace_back(std::stoul(n), n);
	if (numbered.empty()) {
		*error = dir + ": no numbered sub-folders (a stack sequence holds 0/, 1/, … "
			       "each an exposure stack)";
		return false;
	}
	std::sort(numbered.begin(), numbered.end());
	std::vector<ExposureStack> stacks;
	for (const auto &entry : numbered) {
		ExposureStack s;
		if (!ExposureStack::load(join(dir, entry.second), &s, error))
			return false;
		if (!stacks.empty() &&
		    s.images.front().pixels.size() != stacks.front().images.front().pixels.size()) {
			*error = join(dir, entry.second) + ": images are " +
				 size_text(s.images.front().pixels) + " but those of " +
				 stacks.front().dir + " are " +
				 size_text(stacks.front().images.front().pixels) +
				 " (a sequence needs one size)";
			return false;
		}
		stacks.push_back(std::move(s));
	}
	*out = std::move(stacks);
	return true;
}

bool recover_response(const ExposureStack &stack, CameraResponse *out, std::string *error)
{
	CalibrationResult result;
	std::string why;
	if (!calibrate_response(stack.sweep(), CalibrationOptions(), &result, &why)) {
		*error = stack.dir + ": cannot recover the camera response from the stack (" + why +
			 "); give one with crf-file";
		return false;
	}
	*out = result.response;
	return true;
}

bool merge_stack(const ExposureStack &stack, const CameraResponse &response,
		 const MergeOptions &options, cv::Mat *radiance_bgr, std::string *error)
{
	if (stack.images.empty()) {
		*error = stack.dir + ": no images to merge";
		return false;
	}
	const SensorParameters defaults;
	const double to_sim = defaults.full_well_e / defaults.radiance_scale;
	const StackImage &darkest = stack.images.front();
	const StackImage &brightest = stack.images.back();
	const int rows = darkest.pixels.rows;
	const int channels = darkest.pixels.channels();
	const int n = darkest.pixels.cols * channels;

	/* g and w by code: a table per image depth (max_code + 1 entries). w is
	 * ∝ the linear signal f⁻¹(I) (ln E's inverse variance under shot noise),
	 * tapered to 0 at full scale. */
	const double g_top = response.g(options.clip_high);
	struct Table {
		std::vector<float> g, w;
	};
	std::map<double, Table> tables;
	for (const StackImage &image : stack.images) {
		Table &t = tables[image.max_code];
		if (!t.g.empty())
			continue;
		const int size = static_cast<int>(image.max_code) + 1;
		t.g.resize(size);
		t.w.resize(size);
		for (int c = 0; c < size; c++) {
			const double code = c / image.max_code;
			t.g[c] = static_cast<float>(response.g(code));
			const bool used = code >= options.clip_low && code <= options.clip_high;
			t.w[c] = used ? static_cast<float>(std::exp(response.g(code) - g_top) * (1.0 - code))
				      : 0.0f;
		}
	}

	cv::Mat merged(rows, darkest.pixels.cols, CV_32FC(channels));
	std::vector<float> sum_w(n), sum_g(n);
	for (int y = 0; y < rows; y++) {
		std::fill(sum_w.begin(), sum_w.end(), 0.0f);
		std::fill(sum_g.begin(), sum_g.end(), 0.0f);
		for (const StackImage &image : stack.images) {
			const Table &t = tables[image.max_code];
			const float ln_t = static_cast<float>(std::log(image.exposure_value_us()));
			const bool wide = image.pixels.depth() == CV_16U;
			const std::uint8_t *p8 = image.pixels.ptr<std::uint8_t>(y);
			const std::uint16_t *p16 = image.pixels.ptr<std::uint16_t>(y);
			const int top = static_cast<int>(image.max_code);
			for (int i = 0; i < n; i++) {
				const int c = std::min<int>(wide ? p16[i] : p8[i], top);
				sum_w[i] += t.w[c];
				sum_g[i] += t.w[c] * (t.g[c] - ln_t);
			}
		}
		float *dst = merged.ptr<float>(y);
		for (int i = 0; i < n; i++) {
			double ln_e;
			if (sum_w[i] > 0.0f) {
				ln_e = sum_g[i] / sum_w[i];
			} else {
				/* Unused everywhere: clipped in the darkest image or dark in the brightest. */
				const double hi = (darkest.pixels.depth() == CV_16U
							   ? darkest.pixels.ptr<std::uint16_t>(y)[i]
							   : darkest.pixels.ptr<std::uint8_t>(y)[i]) /
						  darkest.max_code;
				const StackImage &pick = hi > 0.5 ? darkest : brightest;
				const double code = (pick.pixels.depth() == CV_16U
							     ? pick.pixels.ptr<std::uint16_t>(y)[i]
							     : pick.pixels.ptr<std::uint8_t>(y)[i]) /
						    pick.max_code;
				ln_e = response.g(std::clamp(code, options.clip_low, options.clip_high)) -
				       std::log(pick.exposure_value_us());
			}
			dst[i] = static_cast<float>(std::exp(ln_e) * to_sim);
		}
	}
	if (channels == 1)
		cv::cvtColor(merged, merged, cv::COLOR_GRAY2BGR);
	*radiance_bgr = merged;
	return true;
}

std::unique_ptr<StackScene> StackScene::open(const std::string &dir, bool sequence,
					     const SceneOptions &options, std::string *error)
{
	std::unique_ptr<StackScene> scene(new StackScene());
	scene->spec_ = (sequence ? "stack-seq:" : "stack:") + dir;
	scene->options_ = options;
	if (sequence) {
		if (!load_stack_sequence(dir, &scene->stacks_, error))
			return nullptr;
	} else {
		ExposureStack s;
		if (!ExposureStack::load(dir, &s, error))
			return nullptr;
		scene->stacks_.push_back(std::move(s));
	}
	if (options.stack_mode != StackMode::Merge)
		return scene;

	CameraResponse given;
	if (!options.stack_response.empty() &&
	    !CameraResponse::open(options.stack_response, &given, error))
		return nullptr;
	for (const ExposureStack &s : scene->stacks_) {
		CameraResponse response = given;
		if (options.stack_response.empty() && !recover_response(s, &response, error))
			return nullptr;
		cv::Mat radiance;
		if (!merge_stack(s, response, MergeOptions(), &radiance, error))
			return nullptr;
		scene->radiance_.push_back(radiance);
	}
	return scene;
}

std::string StackScene::description() const
{
	std::string d = spec_ + " (" + stack_mode_name(options_.stack_mode) + ", " +
			std::to_string(stacks_.size()) + " instant(s), " +
			std::to_string(stacks_.front().images.size()) + " images of " +
			size_text(stacks_.front().images.front().pixels) + ")";
	return d;
}

SceneLayers StackScene::render(int width, int height) const
{
	return render_instant(0, width, height);
}

std::size_t StackScene::instant(std::uint64_t frame) const
{
	/* Past the last instant the sequence holds still: a loop would jump back. */
	return static_cast<std::size_t>(std::min<std::uint64_t>(frame, stacks_.size() - 1));
}

SceneLayers StackScene::render_instant(std::size_t instant, int width, int height) const
{
	if (radiance_.empty()) /* nearest mode renders nothing: capture() answers */
		return {{kLayerDaylight, cv::Mat(height, width, CV_32FC3, cv::Scalar::all(0.0))}};
	const cv::Mat &r = radiance_[std::min(instant, radiance_.size() - 1)];
	return {{kLayerDaylight, resample_cover(r, width, height)}};
}

const StackImage *StackScene::capture(std::uint64_t frame, const ExposureSettings &settings) const
{
	if (options_.stack_mode != StackMode::Nearest)
		return nullptr;
	return &stacks_[instant(frame)].nearest(settings);
}

std::vector<ExposureSettings> StackScene::captured_settings(std::uint64_t frame) const
{
	std::vector<ExposureSettings> out;
	if (options_.stack_mode != StackMode::Nearest)
		return out;
	for (const StackImage &image : stacks_[instant(frame)].images)
		out.push_back(image.settings());
	return out;
}

std::vector<StackImage> render_stack(FrameRenderer &renderer,
				     const std::vector<ExposureSettings> &settings, std::uint64_t frame,
				     std::uint32_t seed)
{
	const OutputFormat format = renderer.format().format;
	const int type = format == OutputFormat::Gray16  ? CV_16UC1
			 : format == OutputFormat::Bgr24 ? CV_8UC3
							 : CV_8UC1;
	std::vector<StackImage> images;
	for (std::size_t k = 0; k < settings.size(); k++) {
		StackImage image;
		char name[32];
		std::snprintf(name, sizeof(name), "image%02zu.png", k);
		image.file = name;
		image.exposure_us = settings[k].exposure_us;
		image.gain_db = settings[k].gain_db;
		image.pixels.create(renderer.format().height, renderer.format().width, type);
		image.max_code = renderer.sensor().max_code();
		FrameRequest req;
		req.index = frame;
		req.settings = image.settings();
		renderer.set_seed(seed + static_cast<std::uint32_t>(k));
		renderer.render(req, image.pixels.data, static_cast<std::ptrdiff_t>(image.pixels.step));
		images.push_back(std::move(image));
	}
	return images;
}

bool write_stack(const std::string &dir, const std::vector<StackImage> &images,
		 const std::string &header, std::string *error)
{
	if (!is_directory(dir)) {
		*error = dir + ": no such folder";
		return false;
	}
	std::ostringstream list;
	list.imbue(std::locale::classic());
	if (!header.empty())
		list << "# " << header << "\n";
	for (const StackImage &image : images) {
		if (image.pixels.depth() == CV_16U && image.max_code != 65535.0) {
			list << "bits " << std::lround(std::log2(image.max_code + 1.0)) << "\n";
			break;
		}
	}
	list << "# file, exposure (s), gain (dB)\n";
	for (const StackImage &image : images) {
		const std::string path = join(dir, image.file);
		bool ok = false;
		try {
			ok = cv::imwrite(path, image.pixels);
		} catch (const cv::Exception &) {
			ok = false;
		}
		if (!ok) {
			*error = path + ": cannot write";
			return false;
		}
		list << image.file << " " << std::setprecision(10) << image.exposure_us * 1e-6
		     << " " << image.gain_db << "\n";
	}
	const std::string list_path = join(dir, ExposureStack::kListName);
	std::ofstream out(list_path);
	out << list.str();
	if (!out.flush()) {
		*error = list_path + ": cannot write";
		return false;
	}
	return true;
}

} /* namespace autoexposure::sim */
