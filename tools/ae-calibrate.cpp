/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * ae-calibrate: estimates a camera's inverse response g(I) = ln f⁻¹(I) from
 * an exposure sweep of a static scene and writes it as a camera response
 * file (docs/camera-response.md).
 *
 *   ae-calibrate --folder DIR --out FILE        images + DIR/exposures.txt
 *   ae-calibrate --simulate RESPONSE --out FILE  a sweep rendered by the simulator
 *   ae-calibrate --pipeline DESC --out FILE      a sweep recorded through GStreamer
 *
 * Exit codes: 0 written, 1 failure (printed), 2 bad usage.
 */
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <gst/gst.h>
#include <gst/video/video.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "autoexposure/camera_response.h"
#include "autoexposure/exposure_settings.h"
#include "autoexposure/sim/exposure_stack.h"
#include "autoexposure/sim/frame_renderer.h"
#include "autoexposure/sim/scene_source.h"
#include "gst/autoexposure/frame-settings-meta.h"
#include "command_line.h"

namespace ae = autoexposure;

namespace {

using ae::cli::kExitFailure;
using ae::cli::kExitOk;
using ae::cli::kExitUsage;
using ae::cli::parse_double;
using ae::cli::parse_int;

void usage(FILE *out)
{
	std::fprintf(out,
		"usage: ae-calibrate (--folder DIR | --simulate RESPONSE | --pipeline DESC)\n"
		"                    --out FILE [options]\n"
		"Estimates the inverse camera response g(I) = ln f^-1(I) from an exposure\n"
		"sweep of a static, constantly lit scene and writes a camera response file.\n"
		"\n"
		"Sources:\n"
		"  --folder DIR        images listed in DIR/exposures.txt, lines 'FILE SECONDS [GAIN_DB]'\n"
		"                      (8/16-bit grey or colour, any format cv::imread reads)\n"
		"  --simulate RESPONSE render the sweep with the simulator: linear, gamma, srgb\n"
		"  --pipeline DESC     record the sweep from a GStreamer pipeline whose source has\n"
		"                      an 'exposure' property in us (hdrsimsrc, aravissrc ...);\n"
		"                      the tool appends '! videoconvert ! appsink'\n"
		"Sweep (--simulate, --pipeline):\n"
		"  --exposures N       images in the sweep (default 12)\n"
		"  --from-us A         shortest exposure, us (default 625)\n"
		"  --to-us B           longest exposure, us (default 160000); steps alternate\n"
		"                      1.25 and 0.75 of the mean step (in stops)\n"
		"Simulator (--simulate):\n"
		"  --scene SPEC        scene (default builtin:default)\n"
		"  --size WxH          frame size (default 640x480)\n"
		"  --seed N            noise seed (default 1)\n"
		"  --save-images DIR   also write the sweep as PNGs + exposures.txt\n"
		"Pipeline (--pipeline):\n"
		"  --element NAME      the element to set 'exposure' on (default: the first\n"
		"                      element that has a double 'exposure' property)\n"
		"  --settle-frames N   without a frame-settings meta, frames skipped after each\n"
		"                      change (default 5); with it, frames are matched by it\n"
		"  --average N         frames averaged per exposure (default 1)\n"
		"  --timeout S         seconds to wait for one frame (default 5)\n"
		"Input and fit:\n"
		"  --bit-depth B       significant bits of 16-bit samples (default: 16 for\n"
		"                      files, the meta's for pipelines; --simulate: 8)\n"
		"  --degree D          polynomial degree of g (default 10, thesis 3.1.2)\n"
		"  --basis log|code    g is a polynomial of ln I (default) or of I\n"
		"  --pixels P          pixel locations sampled (default 4000)\n"
		"  --samples N         samples of the written table (default 1024)\n"
		"  --clip-low L        codes below L count as under-exposed (default 0.02)\n"
		"  --clip-high H       codes above H count as saturated (default 0.98)\n"
		"  --compare SPEC      also print the distance to a known response\n"
		"                      (builtin:NAME or a file; --simulate compares with its own)\n"
		"  --help\n"
		"Exit codes: 0 written, 1 failure, 2 bad usage.\n");
}

struct Options {
	std::string folder, simulate, pipeline, out, compare;
	int exposures = 12;
	double from_us = 625.0, to_us = 160000.0;
	std::string scene = "builtin:default";
	int width = 640, height = 480;
	std::uint32_t seed = 1;
	std::string save_images;
	std::string element;
	int settle_frames = 5;
	int average = 1;
	double timeout_s = 5.0;
	int bit_depth = 0; /* 0: the source's default */
	ae::CalibrationOptions fit;
};

/* ---- --folder ------------------------------------------------------------ */

/* The folder is an exposure stack (the simulator's loader: its format and checks). */
bool read_folder(const Options &o, std::vector<ae::SweepImage> *sweep, std::string *error)
{
	ae::sim::ExposureStack stack;
	if (!ae::sim::ExposureStack::load(o.folder, &stack, error))
		return false;
	if (stack.images.size() < 3) {
		*error = o.folder + "/" + ae::sim::ExposureStack::kListName + ": lists " +
			 std::to_string(stack.images.size()) + " image(s); a sweep needs at least 3";
		return false;
	}
	if (o.bit_depth > 0)
		for (ae::sim::StackImage &image : stack.images)
			if (image.pixels.depth() == CV_16U)
				image.max_code = std::ldexp(1.0, o.bit_depth) - 1.0;
	*sweep = stack.sweep();
	return true;
}

/* ---- --simulate ---------------------------------------------------------- */

/*
 * From from_us to to_us in steps alternating 1.25 and 0.75 of the mean
 * (in stops): with one ratio throughout, g would only be determined up to a
 * wiggle periodic in ln exposure (calibrate_response explains).
 */
std::vector<double> sweep_exposures(const Options &o)
{
	const int n = o.exposures;
	std::vector<double> pos(n, 0.0);
	for (int k = 1; k < n; k++)
		pos[k] = pos[k - 1] + (k % 2 ? 1.25 : 0.75);
	std::vector<double> t(n);
	for (int k = 0; k < n; k++)
		t[k] = o.from_us * std::pow(o.to_us / o.from_us, pos[k] / pos[n - 1]);
	t[n - 1] = o.to_us;
	return t;
}

bool simulate(const Options &o, std::vector<ae::SweepImage> *sweep, std::string *error)
{
	namespace sim = ae::sim;
	sim::ResponseCurve curve;
	if (o.simulate == "linear")
		curve = sim::ResponseCurve::Linear;
	else if (o.simulate == "gamma")
		curve = sim::ResponseCurve::Gamma;
	else if (o.simulate == "srgb")
		curve = sim::ResponseCurve::Srgb;
	else {
		*error = "unknown simulator response '" + o.simulate + "' (linear, gamma, srgb)";
		return false;
	}
	std::unique_ptr<sim::SceneSource> scene = sim::SceneSource::open(o.scene, error);
	if (!scene)
		return false;
	const int bits = o.bit_depth > 0 ? o.bit_depth : 8;
	sim::FrameRenderer r(std::shared_ptr<const sim::SceneSource>(std::move(scene)));
	r.set_format({ bits > 8 ? sim::OutputFormat::Gray16 : sim::OutputFormat::Gray8,
		       o.width, o.height });
	sim::SensorParameters p;
	p.response = curve;
	p.bit_depth = bits;
	r.set_sensor(p);
	r.set_seed(o.seed);

	const std::ptrdiff_t stride = static_cast<std::ptrdiff_t>(r.row_bytes());
	std::vector<std::uint8_t> data(stride * o.height);
	const std::vector<double> t = sweep_exposures(o);
	std::vector<sim::StackImage> saved;
	for (int k = 0; k < o.exposures; k++) {
		sim::FrameRequest req;
		req.index = static_cast<std::uint64_t>(k);
		req.time_s = k / 30.0;
		req.settings.exposure_us = t[k];
		r.render(req, data.data(), stride);
		ae::ImageView view = bits > 8
			? ae::ImageView::gray16(data.data(), o.width, o.height, stride, bits)
			: ae::ImageView::gray8(data.data(), o.width, o.height, stride);
		sweep->push_back({ ae::luma_from_view(view), t[k] });
		if (!o.save_images.empty()) {
			char name[64];
			std::snprintf(name, sizeof name, "sweep_%02d.png", k);
			const cv::Mat m(o.height, o.width, bits > 8 ? CV_16UC1 : CV_8UC1, data.data(),
					stride);
			saved.push_back({name, k + 1, t[k], 0.0, m.clone(), std::ldexp(1.0, bits) - 1.0});
		}
	}
	/* exposures.txt says the bit depth itself ("bits N"): no --bit-depth to read it back. */
	if (!o.save_images.empty() &&
	    !sim::write_stack(o.save_images, saved,
			      "ae-calibrate --simulate " + o.simulate + ", scene " + o.scene + ", " +
				      std::to_string(bits) + "-bit codes",
			      error))
		return false;
	return true;
}

/* ---- --pipeline ---------------------------------------------------------- */

GstElement *find_exposure_element(GstElement *pipeline, const std::string &name)
{
	if (!name.empty())
		return gst_bin_get_by_name(GST_BIN(pipeline), name.c_str());
	GstIterator *it = gst_bin_iterate_recurse(GST_BIN(pipeline));
	GValue item = G_VALUE_INIT;
	GstElement *found = nullptr;
	bool done = false;
	while (!done && !found) {
		switch (gst_iterator_next(it, &item)) {
		case GST_ITERATOR_OK: {
			GstElement *e = GST_ELEMENT(g_value_get_object(&item));
			GParamSpec *ps = g_object_class_find_property(G_OBJECT_GET_CLASS(e), "exposure");
			if (ps && ps->value_type == G_TYPE_DOUBLE && (ps->flags & G_PARAM_WRITABLE))
				found = GST_ELEMENT(gst_object_ref(e));
			g_value_reset(&item);
			break;
		}
		case GST_ITERATOR_RESYNC:
			gst_iterator_resync(it);
			break;
		default:
			done = true;
			break;
		}
	}
	g_value_unset(&item);
	gst_iterator_free(it);
	return found;
}

/* An error or EOS on the bus, as text; empty when there is none. */
std::string bus_problem(GstElement *pipeline)
{
	GstBus *bus = gst_element_get_bus(pipeline);
	std::string what;
	while (GstMessage *msg = gst_bus_pop_filtered(
		       bus, static_cast<GstMessageType>(GST_MESSAGE_ERROR | GST_MESSAGE_EOS))) {
		if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_EOS) {
			what = "the pipeline ended (EOS) before the sweep was complete";
		} else {
			GError *err = nullptr;
			gchar *dbg = nullptr;
			gst_message_parse_error(msg, &err, &dbg);
			what = std::string("pipeline error from ") + GST_OBJECT_NAME(msg->src) + ": " +
			       (err ? err->message : "?") + (dbg ? std::string(" (") + dbg + ")" : "");
			g_clear_error(&err);
			g_free(dbg);
		}
		gst_message_unref(msg);
		if (!what.empty())
			break;
	}
	gst_object_unref(bus);
	return what;
}

struct PipelineGuard {
	GstElement *pipeline = nullptr;
	GstElement *sink = nullptr;
	GstElement *source = nullptr;
	~PipelineGuard()
	{
		if (pipeline)
			gst_element_set_state(pipeline, GST_STATE_NULL);
		if (source)
			gst_object_unref(source);
		if (sink)
			gst_object_unref(sink);
		if (pipeline)
			gst_object_unref(pipeline);
	}
};

/* One frame as luma, with the meta (or nullptr); false + reason on failure. */
bool frame_luma(GstSample *sample, int bit_depth_option, cv::Mat *luma,
		const GstAeFrameSettingsMeta **meta, std::string *error)
{
	GstBuffer *buf = gst_sample_get_buffer(sample);
	GstCaps *caps = gst_sample_get_caps(sample);
	GstVideoInfo info;
	if (!buf || !caps || !gst_video_info_from_caps(&info, caps)) {
		*error = "a frame without video caps";
		return false;
	}
	*meta = gst_buffer_get_ae_frame_settings_meta(buf);
	GstVideoFrame frame;
	if (!gst_video_frame_map(&frame, &info, buf, GST_MAP_READ)) {
		*error = "cannot map a frame";
		return false;
	}
	const int w = GST_VIDEO_FRAME_WIDTH(&frame), h = GST_VIDEO_FRAME_HEIGHT(&frame);
	const void *data = GST_VIDEO_FRAME_PLANE_DATA(&frame, 0);
	const std::ptrdiff_t stride = GST_VIDEO_FRAME_PLANE_STRIDE(&frame, 0);
	ae::ImageView view;
	if (GST_VIDEO_FRAME_FORMAT(&frame) == GST_VIDEO_FORMAT_GRAY16_LE) {
		int bits = bit_depth_option > 0 ? bit_depth_option : 16;
		if (bit_depth_option <= 0 && *meta && (*meta)->bit_depth > 0)
			bits = static_cast<int>((*meta)->bit_depth);
		view = ae::ImageView::gray16(data, w, h, stride, bits);
	} else {
		view = ae::ImageView::gray8(data, w, h, stride);
	}
	*luma = ae::luma_from_view(view);
	gst_video_frame_unmap(&frame);
	if (luma->empty()) {
		*error = "a frame the core cannot read";
		return false;
	}
	return true;
}

bool record_pipeline(const Options &o, std::vector<ae::SweepImage> *sweep, std::string *error)
{
	gst_init(nullptr, nullptr);
	const std::string desc = o.pipeline +
		" ! videoconvert ! video/x-raw,format=(string){GRAY8,GRAY16_LE}"
		" ! appsink name=ae_calibrate_sink sync=false max-buffers=2 drop=false";
	GError *err = nullptr;
	PipelineGuard g;
	g.pipeline = gst_parse_launch(desc.c_str(), &err);
	if (!g.pipeline || err) {
		*error = std::string("cannot build the pipeline '") + desc + "': " +
			 (err ? err->message : "?");
		g_clear_error(&err);
		return false;
	}
	if (GST_IS_BIN(g.pipeline))
		g.sink = gst_bin_get_by_name(GST_BIN(g.pipeline), "ae_calibrate_sink");
	if (!g.sink) {
		*error = "the pipeline has no appsink (is the appsink plugin installed?)";
		return false;
	}
	g.source = find_exposure_element(g.pipeline, o.element);
	if (!g.source) {
		*error = o.element.empty()
			? "no element of the pipeline has a double 'exposure' property"
			: "no element named '" + o.element + "' in the pipeline";
		return false;
	}
	GParamSpec *ps = g_object_class_find_property(G_OBJECT_GET_CLASS(g.source), "exposure");
	if (!ps || ps->value_type != G_TYPE_DOUBLE) {
		*error = std::string(GST_OBJECT_NAME(g.source)) + " has no double 'exposure' property";
		return false;
	}
	const std::vector<double> t = sweep_exposures(o);
	g_object_set(g.source, "exposure", t[0], nullptr);
	if (gst_element_set_state(g.pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
		std::string why = bus_problem(g.pipeline);
		*error = "the pipeline does not start" + (why.empty() ? "" : ": " + why);
		return false;
	}

	const GstClockTime timeout = static_cast<GstClockTime>(o.timeout_s * GST_SECOND);
	/* Frames to wait for one whose meta shows the requested exposure. */
	const int max_wait = std::max(30, 4 * o.settle_frames);
	for (int k = 0; k < o.exposures; k++) {
		g_object_set(g.source, "exposure", t[k], nullptr);
		double set = t[k];
		g_object_get(g.source, "exposure", &set, nullptr); /* as clamped by the element */
		cv::Mat sum;
		int taken = 0, seen = 0;
		double value_sum = 0.0;
		while (taken < o.average) {
			GstSample *sample = nullptr;
			g_signal_emit_by_name(g.sink, "try-pull-sample", timeout, &sample);
			if (!sample) {
				std::string why = bus_problem(g.pipeline);
				*error = why.empty() ? "no frame within " + std::to_string(o.timeout_s) +
							       " s at exposure " + std::to_string(set) + " us"
						     : why;
				return false;
			}
			cv::Mat luma;
			const GstAeFrameSettingsMeta *meta = nullptr;
			std::string why;
			const bool ok = frame_luma(sample, o.bit_depth, &luma, &meta, &why);
			double value = set;
			bool use = ok;
			seen++;
			if (ok && meta) {
				/* A frame taken with the setting asked for (0.5 % or 1 us). */
				use = std::fabs(meta->exposure_us - set) <= std::max(1.0, 5e-3 * set);
				value = meta->exposure_us * ae::db_to_linear(meta->gain_db);
			} else if (ok) {
				use = seen > o.settle_frames;
			}
			gst_sample_unref(sample);
			if (!ok) {
				*error = why;
				return false;
			}
			if (!use) {
				if (seen > max_wait) {
					*error = "no frame taken with exposure " + std::to_string(set) +
						 " us within " + std::to_string(max_wait) +
						 " frames (the meta says " +
						 std::to_string(meta ? meta->exposure_us : 0.0) +
						 " us: does the camera round or limit it?)";
					return false;
				}
				continue;
			}
			if (sum.empty())
				sum = cv::Mat::zeros(luma.size(), CV_32FC1);
			if (luma.size() != sum.size()) {
				*error = "the frame size changed during the sweep";
				return false;
			}
			sum += luma;
			value_sum += value;
			taken++;
		}
		sweep->push_back({ sum / taken, value_sum / taken });
		std::fprintf(stderr, "ae-calibrate: exposure %d/%d: %.1f us\n", k + 1, o.exposures,
			     value_sum / taken);
	}
	return true;
}

/* ---- main ---------------------------------------------------------------- */

int run(const Options &o)
{
	std::vector<ae::SweepImage> sweep;
	std::string error;
	bool ok;
	std::string source;
	if (!o.folder.empty()) {
		ok = read_folder(o, &sweep, &error);
		source = "folder " + o.folder;
	} else if (!o.simulate.empty()) {
		ok = simulate(o, &sweep, &error);
		source = "simulator, response " + o.simulate + ", scene " + o.scene;
	} else {
		ok = record_pipeline(o, &sweep, &error);
		source = "pipeline " + o.pipeline;
	}
	if (!ok) {
		std::fprintf(stderr, "ae-calibrate: %s\n", error.c_str());
		return kExitFailure;
	}

	ae::CalibrationResult result;
	if (!ae::calibrate_response(sweep, o.fit, &result, &error)) {
		std::fprintf(stderr, "ae-calibrate: calibration failed: %s\n", error.c_str());
		return kExitFailure;
	}
	double lo_t = sweep[0].exposure, hi_t = sweep[0].exposure;
	for (const ae::SweepImage &s : sweep) {
		lo_t = std::min(lo_t, s.exposure);
		hi_t = std::max(hi_t, s.exposure);
	}
	char comment[1024];
	std::snprintf(comment, sizeof comment,
		      "ae-calibrate: %s\n"
		      "%zu images, exposures %.6g..%.6g (%.2f stops), %d pixels, %d samples\n"
		      "polynomial of %s, degree %d, over I %.4f..%.4f (%d refits), "
		      "rms residual %.5f codes\n"
		      "anchor g(%.3g) = ln(%.3g)",
		      source.c_str(), sweep.size(), lo_t, hi_t, std::log2(hi_t / lo_t),
		      result.pixels_used, result.samples_used,
		      o.fit.basis == ae::CalibrationOptions::Basis::Code ? "I" : "ln I",
		      o.fit.degree, result.domain_lo, result.domain_hi, result.refits,
		      result.rms_code, o.fit.anchor, o.fit.anchor);
	ae::CameraResponse response = result.response;
	response.set_name("calibrated");
	{
		std::ofstream out(o.out, std::ios::binary | std::ios::trunc);
		if (!out) {
			std::fprintf(stderr, "ae-calibrate: %s: cannot write (%s)\n", o.out.c_str(),
				     std::strerror(errno));
			return kExitFailure;
		}
		response.write(out, comment);
		out.flush();
		if (!out) {
			std::fprintf(stderr, "ae-calibrate: %s: write failed\n", o.out.c_str());
			return kExitFailure;
		}
	}
	std::printf("wrote %s: %d samples, valid I %.4f..%.4f, %zu images, %d pixels, "
		    "rms residual %.5f codes\n",
		    o.out.c_str(), response.size(), response.valid_min(), response.valid_max(),
		    sweep.size(), result.pixels_used, result.rms_code);

	std::string compare = o.compare;
	if (compare.empty() && !o.simulate.empty())
		compare = "builtin:" + o.simulate;
	if (!compare.empty()) {
		ae::CameraResponse ref;
		if (!ae::CameraResponse::open(compare, &ref, &error)) {
			std::fprintf(stderr, "ae-calibrate: --compare: %s\n", error.c_str());
			return kExitFailure;
		}
		double dg = 0.0;
		for (int k = 0; k <= 200; k++) {
			const double c = 0.1 + 0.8 * k / 200.0;
			dg = std::max(dg, std::fabs(response.g_prime(c) / ref.g_prime(c) - 1.0));
		}
		const double lo = std::max(0.05, response.valid_min());
		const double hi = std::min(0.95, response.valid_max());
		std::printf("vs %s: max error %.3f %% of range (f^-1 normalised on I 0.05..0.95; "
			    "%.3f %% on the valid part %.3f..%.3f), "
			    "g' max relative error %.2f %% (I 0.1..0.9)\n",
			    compare.c_str(), 100.0 * ae::response_distance(response, ref),
			    100.0 * ae::response_distance(response, ref, lo, hi), lo, hi,
			    100.0 * dg);
	}
	return kExitOk;
}

} /* namespace */

int main(int argc, char **argv)
{
	Options o;
	auto bad = [](const std::string &what) {
		std::fprintf(stderr, "ae-calibrate: %s\n", what.c_str());
		usage(stderr);
		return kExitUsage;
	};
	for (int i = 1; i < argc; i++) {
		const std::string arg = argv[i];
		if (arg == "--help" || arg == "-h") {
			usage(stdout);
			return kExitOk;
		}
		if (arg.rfind("--", 0) != 0)
			return bad("unexpected argument '" + arg + "'");
		if (i + 1 >= argc)
			return bad(arg + " needs a value");
		const std::string v = argv[++i];
		double d = 0.0;
		int n = 0;
		auto need_int = [&](int min, int max, int *out) {
			if (!parse_int(v, &n) || n < min || n > max)
				return false;
			*out = n;
			return true;
		};
		auto need_double = [&](double min, double max, double *out) {
			if (!parse_double(v, &d) || d < min || d > max)
				return false;
			*out = d;
			return true;
		};
		bool ok = true;
		if (arg == "--folder")
			o.folder = v;
		else if (arg == "--simulate")
			o.simulate = v;
		else if (arg == "--pipeline")
			o.pipeline = v;
		else if (arg == "--out")
			o.out = v;
		else if (arg == "--compare")
			o.compare = v;
		else if (arg == "--exposures")
			ok = need_int(3, 1000, &o.exposures);
		else if (arg == "--from-us")
			ok = need_double(1e-3, 1e9, &o.from_us);
		else if (arg == "--to-us")
			ok = need_double(1e-3, 1e9, &o.to_us);
		else if (arg == "--scene")
			o.scene = v;
		else if (arg == "--size") {
			const std::size_t x = v.find('x');
			ok = x != std::string::npos && parse_int(v.substr(0, x), &o.width) &&
			     parse_int(v.substr(x + 1), &o.height) && o.width >= 8 &&
			     o.height >= 8 && o.width <= 16384 && o.height <= 16384;
		} else if (arg == "--seed") {
			ok = need_int(0, 2147483647, &n);
			o.seed = static_cast<std::uint32_t>(n);
		} else if (arg == "--save-images")
			o.save_images = v;
		else if (arg == "--element")
			o.element = v;
		else if (arg == "--settle-frames")
			ok = need_int(0, 1000, &o.settle_frames);
		else if (arg == "--average")
			ok = need_int(1, 1000, &o.average);
		else if (arg == "--timeout")
			ok = need_double(0.01, 3600, &o.timeout_s);
		else if (arg == "--bit-depth")
			ok = need_int(1, 16, &o.bit_depth);
		else if (arg == "--degree")
			ok = need_int(2, 15, &o.fit.degree);
		else if (arg == "--pixels")
			ok = need_int(10, 10000000, &o.fit.pixels);
		else if (arg == "--samples")
			ok = need_int(ae::CameraResponse::kMinSamples,
				      ae::CameraResponse::kMaxSamples, &o.fit.table_samples);
		else if (arg == "--clip-low")
			ok = need_double(0.0, 1.0, &o.fit.clip_low);
		else if (arg == "--clip-high")
			ok = need_double(0.0, 1.0, &o.fit.clip_high);
		else if (arg == "--basis") {
			ok = v == "log" || v == "code";
			o.fit.basis = v == "code" ? ae::CalibrationOptions::Basis::Code
						  : ae::CalibrationOptions::Basis::LogCode;
		}
		else
			return bad("unknown option '" + arg + "'");
		if (!ok)
			return bad("bad value '" + v + "' for " + arg);
	}
	const int sources = !o.folder.empty() + !o.simulate.empty() + !o.pipeline.empty();
	if (sources != 1)
		return bad("give exactly one of --folder, --simulate, --pipeline");
	if (o.out.empty())
		return bad("--out FILE is required");
	if (!(o.to_us > o.from_us))
		return bad("--to-us must be above --from-us");
	if (!(o.fit.clip_low < o.fit.clip_high))
		return bad("--clip-low must be below --clip-high");
	if (!o.simulate.empty() && o.bit_depth == 0)
		o.bit_depth = 8;
	return run(o);
}
