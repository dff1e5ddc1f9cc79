/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * ae-perf: what the autoexposure element costs per frame.
 *
 * Two groups of Google Benchmark cases:
 *  - BM_Meter/…: the core autoexposure::meter() on one image in memory, for
 *    the frame sizes, pixel formats and metering modes the element meets;
 *  - BM_Element/…: the whole element in a GstHarness, one buffer pushed per
 *    iteration, driving a small in-process camera so the controller really
 *    runs and the actuator really writes;
 *  - BM_Controller/…: one controller's process() per frame at 752×480,
 *    1280×800 and 1920×1200, GRAY8 and GRAY16, each also with the scalar
 *    reference loops (…/reference); …_full: the gamma methods with
 *    working-width=0 at 1280×800;
 *  - BM_Decision/…: one decision of the methods that spend several frames on
 *    it (particle-filter, sweep; mean side by side), and BM_DecisionFrame/…:
 *    one of their frames' measure alone, in ae-perf-decision.cpp.
 *  - BM_Loop/…: the control loop's bookkeeping besides the controller, side by
 *    side with the path before ExposureLoop, in ae-perf-loop.cpp.
 *
 * The plugin is loaded from the build tree unless GST_PLUGIN_PATH_1_0 (or
 * GST_PLUGIN_PATH) says otherwise; the system plugins are left out unless
 * GST_PLUGIN_SYSTEM_PATH_1_0 (or GST_PLUGIN_SYSTEM_PATH) is set.
 *
 *   taskset -c 0 build/tools/ae-perf --benchmark_repetitions=5 \
 *       --benchmark_report_aggregates_only=true
 *
 * docs/performance.md holds the figures and explains each case.
 */
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <gst/check/gstharness.h>
#include <gst/gst.h>

#include "autoexposure/controller.h"
#include "autoexposure/image_view.h"
#include "autoexposure/metering.h"
#include "autoexposure/metrics/reference_kernels.h"
#include "autoexposure/sim/frame_renderer.h"
#include "autoexposure/sim/scene_source.h"
#include "gst/autoexposure/frame-settings-meta.h"

namespace ae = autoexposure;

namespace {

/* ------------------------------------------------------------------ */
/* Test images                                                          */

/*
 * A fixed random texture, bytes 1..255 read as v/128 (0..2, mean 1). Scaled
 * by a level it gives frames of a chosen mean brightness whose pixels spread
 * over the whole range, dark and (for bright levels) clipped ones included.
 */
std::vector<std::uint8_t> texture(int width, int height)
{
	std::mt19937 rng(1234);
	std::uniform_int_distribution<int> d(1, 255);
	std::vector<std::uint8_t> t(static_cast<std::size_t>(width) * height);
	for (auto &v : t)
		v = static_cast<std::uint8_t>(d(rng));
	return t;
}

int bytes_per_pixel(ae::PixelFormat f)
{
	switch (f) {
	case ae::PixelFormat::Gray8:
	case ae::PixelFormat::Bayer8:
		return 1;
	case ae::PixelFormat::Gray16:
		return 2;
	case ae::PixelFormat::Rgb24:
	case ae::PixelFormat::Bgr24:
		return 3;
	default:
		return 4;
	}
}

/* Bytes of a @p width × @p height image of @p format, rows packed, mean about 40 %. */
std::vector<std::uint8_t> make_image(ae::PixelFormat format, int width, int height, int bit_depth)
{
	const std::vector<std::uint8_t> t = texture(width, height);
	const std::size_t n = t.size();
	std::vector<std::uint8_t> img;
	switch (format) {
	case ae::PixelFormat::Gray8:
		img.resize(n);
		for (std::size_t i = 0; i < n; i++)
			img[i] = static_cast<std::uint8_t>(std::min(255, t[i] * 102 / 128));
		break;
	case ae::PixelFormat::Gray16: {
		const int max = (1 << bit_depth) - 1;
		img.resize(2 * n);
		for (std::size_t i = 0; i < n; i++) {
			const auto v = static_cast<std::uint16_t>(std::min(max, t[i] * (max * 2 / 5) / 128));
			img[2 * i] = static_cast<std::uint8_t>(v & 0xff);
			img[2 * i + 1] = static_cast<std::uint8_t>(v >> 8);
		}
		break;
	}
	case ae::PixelFormat::Bayer8: /* the sensor's pixels, as GRAY8's */
		img.resize(n);
		for (std::size_t i = 0; i < n; i++)
			img[i] = static_cast<std::uint8_t>(std::min(255, t[i] * 102 / 128));
		break;
	default: { /* packed RGB: 3 or 4 bytes a pixel, the padding byte 0xff */
		const std::size_t bpp = static_cast<std::size_t>(bytes_per_pixel(format));
		img.assign(bpp * n, 0xff);
		for (std::size_t i = 0; i < n; i++) {
			const int v = std::min(255, t[i] * 102 / 128);
			img[bpp * i + 0] = static_cast<std::uint8_t>(v);
			img[bpp * i + 1] = static_cast<std::uint8_t>(std::min(255, v + 10));
			img[bpp * i + 2] = static_cast<std::uint8_t>(std::max(0, v - 10));
		}
		break;
	}
	}
	return img;
}

/* ------------------------------------------------------------------ */
/* BM_Meter: the core metering loop                                     */

struct MeterCase {
	ae::PixelFormat format;
	int width;
	int height;
	int bit_depth;
	ae::MeteringMode mode;
	int frames; /* > 1: cycle through this many copies, so they cannot stay in cache */
	bool reference = false; /* the scalar packed RGB / Bayer rows (set_reference_kernels) */
};

void BM_Meter(benchmark::State &state, MeterCase c)
{
	const std::vector<std::uint8_t> one = make_image(c.format, c.width, c.height, c.bit_depth);
	std::vector<std::vector<std::uint8_t>> frames(static_cast<std::size_t>(c.frames), one);
	const std::ptrdiff_t stride = static_cast<std::ptrdiff_t>(c.width) * bytes_per_pixel(c.format);

	std::vector<ae::ImageView> views;
	for (const auto &f : frames) {
		if (c.format == ae::PixelFormat::Gray8)
			views.push_back(ae::ImageView::gray8(f.data(), c.width, c.height, stride));
		else if (c.format == ae::PixelFormat::Gray16)
			views.push_back(ae::ImageView::gray16(f.data(), c.width, c.height, stride,
							      c.bit_depth));
		else
			views.push_back(ae::ImageView::packed(c.format, f.data(), c.width, c.height,
							      stride));
	}

	ae::MeteringSpec spec;
	spec.mode = c.mode;
	if (c.mode == ae::MeteringMode::Rectangle)
		spec.rect = ae::NormalizedRect{0.25, 0.25, 0.5, 0.5};

	std::size_t i = 0;
	double mean = 0.0;
	ae::set_reference_kernels(c.reference);
	for (auto _ : state) {
		ae::MeteringResult r = ae::meter(views[i], spec);
		benchmark::DoNotOptimize(r);
		mean = r.mean;
		i = (i + 1) % views.size();
	}
	ae::set_reference_kernels(false);
	if (mean <= 0.0 || mean >= 1.0) {
		state.SkipWithError("meter() gave an implausible mean");
		return;
	}
	state.counters["mean"] = mean;
	state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(c.width) * c.height);
	state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(stride) * c.height);
}

using F = ae::PixelFormat;
using M = ae::MeteringMode;

BENCHMARK_CAPTURE(BM_Meter, gray8_1920x1200_frame, MeterCase{F::Gray8, 1920, 1200, 8, M::FullFrame, 1})
	->Unit(benchmark::kMicrosecond);
/* 16 frames, 37 MB: more than the last-level cache, as camera frames fresh from DMA are. */
BENCHMARK_CAPTURE(BM_Meter, gray8_1920x1200_frame_uncached,
		  MeterCase{F::Gray8, 1920, 1200, 8, M::FullFrame, 16})
	->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Meter, gray8_640x480_frame, MeterCase{F::Gray8, 640, 480, 8, M::FullFrame, 1})
	->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Meter, gray16_12bit_1920x1200_frame,
		  MeterCase{F::Gray16, 1920, 1200, 12, M::FullFrame, 1})
	->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Meter, gray16_16bit_1920x1200_frame,
		  MeterCase{F::Gray16, 1920, 1200, 16, M::FullFrame, 1})
	->Unit(benchmark::kMicrosecond);
/* Each packed RGB layout and Bayer (1920×1200 sensor pixels, a 960×600 luma
 * image), beside its scalar reference rows. */
#define AE_METER_PACKED(name, format)                                                         \
	BENCHMARK_CAPTURE(BM_Meter, name##_1920x1200_frame,                                  \
			  MeterCase{format, 1920, 1200, 8, M::FullFrame, 1, false})           \
		->Unit(benchmark::kMicrosecond);                                              \
	BENCHMARK_CAPTURE(BM_Meter, name##_1920x1200_frame/reference,                        \
			  MeterCase{format, 1920, 1200, 8, M::FullFrame, 1, true})            \
		->Unit(benchmark::kMicrosecond)
AE_METER_PACKED(rgb, F::Rgb24);
AE_METER_PACKED(bgr, F::Bgr24);
AE_METER_PACKED(rgbx, F::Rgbx32);
AE_METER_PACKED(bgrx, F::Bgrx32);
AE_METER_PACKED(xrgb, F::Xrgb32);
AE_METER_PACKED(xbgr, F::Xbgr32);
AE_METER_PACKED(bayer, F::Bayer8);
BENCHMARK_CAPTURE(BM_Meter, bgrx_1920x1200_centre_weighted,
		  MeterCase{F::Bgrx32, 1920, 1200, 8, M::CentreWeighted, 1, false})
	->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Meter, gray8_1920x1200_roi_centre_half,
		  MeterCase{F::Gray8, 1920, 1200, 8, M::Rectangle, 1})
	->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Meter, gray8_1920x1200_centre_weighted,
		  MeterCase{F::Gray8, 1920, 1200, 8, M::CentreWeighted, 1})
	->Unit(benchmark::kMicrosecond);

/* ------------------------------------------------------------------ */
/* A camera to drive: a plain element with exposure and gain            */

#define AE_PERF_TYPE_CAMERA (ae_perf_camera_get_type())
G_DECLARE_FINAL_TYPE(AePerfCamera, ae_perf_camera, AE_PERF, CAMERA, GstElement)

struct _AePerfCamera {
	GstElement parent;
	double exposure_us; /* guarded by the object lock: the actuator writes from its thread */
	double gain_db;
	guint64 writes;
};

G_DEFINE_TYPE(AePerfCamera, ae_perf_camera, GST_TYPE_ELEMENT)

enum { CAMERA_PROP_0, CAMERA_PROP_EXPOSURE, CAMERA_PROP_GAIN };

void ae_perf_camera_set_property(GObject *object, guint id, const GValue *value, GParamSpec *pspec)
{
	AePerfCamera *self = AE_PERF_CAMERA(object);
	GST_OBJECT_LOCK(self);
	switch (id) {
	case CAMERA_PROP_EXPOSURE:
		self->exposure_us = g_value_get_double(value);
		self->writes++;
		break;
	case CAMERA_PROP_GAIN:
		self->gain_db = g_value_get_double(value);
		break;
	default:
		G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
		break;
	}
	GST_OBJECT_UNLOCK(self);
}

void ae_perf_camera_get_property(GObject *object, guint id, GValue *value, GParamSpec *pspec)
{
	AePerfCamera *self = AE_PERF_CAMERA(object);
	GST_OBJECT_LOCK(self);
	switch (id) {
	case CAMERA_PROP_EXPOSURE:
		g_value_set_double(value, self->exposure_us);
		break;
	case CAMERA_PROP_GAIN:
		g_value_set_double(value, self->gain_db);
		break;
	default:
		G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
		break;
	}
	GST_OBJECT_UNLOCK(self);
}

void ae_perf_camera_class_init(AePerfCameraClass *klass)
{
	GObjectClass *gobject_class = G_OBJECT_CLASS(klass);
	gobject_class->set_property = ae_perf_camera_set_property;
	gobject_class->get_property = ae_perf_camera_get_property;
	const auto rw = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS);
	g_object_class_install_property(gobject_class, CAMERA_PROP_EXPOSURE,
		g_param_spec_double("exposure", "Exposure", "Shutter time, µs", 10.0, 1e6, 10000.0, rw));
	g_object_class_install_property(gobject_class, CAMERA_PROP_GAIN,
		g_param_spec_double("gain", "Gain", "Analogue gain, dB", 0.0, 24.0, 0.0, rw));
	gst_element_class_set_static_metadata(GST_ELEMENT_CLASS(klass), "ae-perf camera",
		"Source/Video", "Exposure and gain for the benchmark to drive", "autoexposure developers");
}

void ae_perf_camera_init(AePerfCamera *self)
{
	self->exposure_us = 10000.0;
	self->gain_db = 0.0;
}

/* ------------------------------------------------------------------ */
/* BM_Element: the element in a harness                                 */

constexpr int kWidth = 1920;
constexpr int kHeight = 1200;
constexpr int kFps = 30;
/* Brightness levels the simulated sensor can show: 2^-5 .. 1 of full scale in
 * 128 log steps (2.8 % apart, finer than the mean controller's 3 % dead band). */
constexpr int kLevels = 128;
constexpr double kLevelLog2Min = -5.0;

/* One GRAY8 frame per brightness level, made on first use: the benchmark loop only picks one. */
std::vector<GstBuffer *> level_buffers_made;

const std::vector<GstBuffer *> &level_buffers()
{
	std::vector<GstBuffer *> &buffers = level_buffers_made;
	if (!buffers.empty())
		return buffers;
	const std::vector<std::uint8_t> t = texture(kWidth, kHeight);
	for (int k = 0; k < kLevels; k++) {
		const double mean = std::exp2(kLevelLog2Min * (1.0 - static_cast<double>(k) / (kLevels - 1)));
		std::uint8_t lut[256];
		for (int v = 0; v < 256; v++)
			lut[v] = static_cast<std::uint8_t>(std::min(255L, std::lround(255.0 * mean * v / 128.0)));
		GstBuffer *b = gst_buffer_new_allocate(nullptr, t.size(), nullptr);
		GstMapInfo map;
		gst_buffer_map(b, &map, GST_MAP_WRITE);
		for (std::size_t i = 0; i < t.size(); i++)
			map.data[i] = lut[t[i]];
		gst_buffer_unmap(b, &map);
		buffers.push_back(b);
	}
	return buffers;
}

/* Level index of a frame of mean brightness @p mean (fraction of full scale). */
std::size_t level_for(double mean)
{
	const double k = (std::log2(std::max(mean, 1e-9)) - kLevelLog2Min) / -kLevelLog2Min * (kLevels - 1);
	return static_cast<std::size_t>(std::clamp(static_cast<int>(std::lround(k)), 0, kLevels - 1));
}

enum class Scene {
	/* One frame at the target brightness, whatever the settings; no settings meta from the
	 * source (like aravissrc or v4l2src), so the element adds one to every buffer. */
	FixedFrame,
	/* A linear sensor under constant light that attaches what each frame was taken with
	 * (like hdrsimsrc): the controller converges and then holds. */
	SteadyLight,
	/* The same under light swinging ±1 EV over 2 s: the controller keeps tracking. */
	ChangingLight,
};

/*
 * The next frame of @p scene at frame number @p n, a new buffer (no pixels
 * copied), with the settings meta the camera attaches in the closed-loop scenes.
 */
GstBuffer *next_frame(Scene scene, AePerfCamera *camera, guint64 n)
{
	const std::vector<GstBuffer *> &levels = level_buffers();
	if (scene == Scene::FixedFrame)
		return gst_buffer_copy(levels[level_for(0.4)]);
	GST_OBJECT_LOCK(camera);
	const double exposure_us = camera->exposure_us;
	const double gain_db = camera->gain_db;
	GST_OBJECT_UNLOCK(camera);
	const double light = scene == Scene::ChangingLight ?
		std::exp2(std::sin(2.0 * G_PI * static_cast<double>(n) / (2.0 * kFps))) : 1.0;
	/* 20 ms at 0 dB gives a mean of 0.4 under light 1. */
	const double mean = 0.2 * light * exposure_us * std::pow(10.0, gain_db / 20.0) / 10000.0;
	GstBuffer *b = gst_buffer_copy(levels[level_for(mean)]);
	gst_buffer_add_ae_frame_settings_meta(b, exposure_us, gain_db, 0.0,
					      GST_AE_FRAME_SETTINGS_FLAG_FROM_SOURCE);
	return b;
}

struct BusTally {
	guint64 messages = 0;
	guint64 process_ns = 0;
	guint64 warnings = 0;
	std::string state;
};

/* What an application's bus watch would do: take every message and let it go. */
void drain_bus(GstBus *bus, BusTally *tally)
{
	while (GstMessage *m = gst_bus_pop(bus)) {
		if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ELEMENT &&
		    gst_message_has_name(m, "autoexposure")) {
			const GstStructure *s = gst_message_get_structure(m);
			guint64 ns = 0;
			gst_structure_get_uint64(s, "process-time", &ns);
			tally->process_ns += ns;
			tally->messages++;
			const gchar *st = gst_structure_get_string(s, "state");
			tally->state = st ? st : "";
		} else if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_WARNING ||
			   GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
			GError *err = nullptr;
			gchar *dbg = nullptr;
			if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_WARNING)
				gst_message_parse_warning(m, &err, &dbg);
			else
				gst_message_parse_error(m, &err, &dbg);
			std::fprintf(stderr, "ae-perf: element says: %s\n", err->message);
			g_clear_error(&err);
			g_free(dbg);
			tally->warnings++;
		}
		gst_message_unref(m);
	}
}

/*
 * One controller's process() per frame at 1280×800 (issue 3's budget: ≤ 1 ms
 * for GRAY8, ≤ 1.5 ms for GRAY16 on one core): the procedural room rendered by
 * the simulator at a mid exposure, four frames in turn so the controller keeps
 * working (its request is ignored: the frames do not change with it).
 */
void BM_Controller(benchmark::State &state, autoexposure::Algorithm algorithm, bool sixteen_bit,
		   bool with_target = false, int kW = 1280, int kH = 800, bool reference = false,
		   double working_width = -1.0)
{
	namespace sim = autoexposure::sim;
	using namespace autoexposure;
	constexpr int kFrames = 4;
	std::string error;
	std::shared_ptr<const sim::SceneSource> scene = sim::SceneSource::open("builtin:default", &error);
	if (!scene) {
		state.SkipWithError(error.c_str());
		return;
	}
	sim::FrameRenderer renderer(scene);
	renderer.set_format({sixteen_bit ? sim::OutputFormat::Gray16 : sim::OutputFormat::Gray8, kW, kH});
	const int bpp = sixteen_bit ? 2 : 1;
	std::vector<std::vector<std::uint8_t>> frames(kFrames,
						      std::vector<std::uint8_t>(std::size_t(kW) * kH * bpp));
	std::vector<ImageView> views;
	for (int f = 0; f < kFrames; f++) {
		sim::FrameRequest req;
		req.index = static_cast<std::uint64_t>(f);
		req.settings.exposure_us = 5000.0 * (f + 1);
		req.settings.focus = 0.5;
		renderer.render(req, frames[f].data(), kW * bpp);
		views.push_back(sixteen_bit
			? ImageView::gray16(frames[f].data(), kW, kH, kW * 2, 12)
			: ImageView::gray8(frames[f].data(), kW, kH, kW));
	}
	std::unique_ptr<Controller> ctrl = create_controller(algorithm, &error);
	if (!ctrl) {
		state.SkipWithError(error.c_str());
		return;
	}
	/* < 0: the controller's own working width. */
	if (working_width >= 0.0 &&
	    !ctrl->parameters().set({{"working-width", working_width}}, &error)) {
		state.SkipWithError(error.c_str());
		return;
	}
	ExposureLimits limits;
	ctrl->configure(limits, ExposureSettings{});
	const MeteringSpec spec;
	/* A detected target, ~10 % of the frame wide, as the apriltag element reports it. */
	TargetList targets;
	if (with_target) {
		TargetQuad q;
		const double c[8] = {0.45, 0.58, 0.55, 0.58, 0.55, 0.42, 0.45, 0.42};
		std::copy(c, c + 8, q.corners);
		targets.push_back(q);
	}
	/* The scalar reference loops (reference_kernels.h), for the speed-up
	 * as a ratio in one run. */
	set_reference_kernels(reference);
	std::uint64_t n = 0;
	for (auto _ : state) {
		const int f = static_cast<int>(n % kFrames);
		FrameContext ctx;
		ctx.frame = n++;
		ctx.image = &views[f];
		ctx.targets = &targets;
		ctx.taken_with.exposure_us = 5000.0 * (f + 1);
		ctx.metering = &spec;
		ctx.meter = meter(views[f], spec);
		benchmark::DoNotOptimize(ctrl->process(ctx));
	}
	set_reference_kernels(false);
	state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

/* Each method at three sizes, GRAY8 and GRAY16 (12-bit), and beside each the
 * same with the scalar reference loops (…/reference). */
#define AE_BENCH_CONTROLLER_AT(name, algorithm, w, h)                                            \
	BENCHMARK_CAPTURE(BM_Controller, name##_gray8_##w##x##h, algorithm, false, false, w, h)   \
		->Unit(benchmark::kMicrosecond);                                                  \
	BENCHMARK_CAPTURE(BM_Controller, name##_gray8_##w##x##h/reference, algorithm, false,      \
			  false, w, h, true)                                                      \
		->Unit(benchmark::kMicrosecond);                                                  \
	BENCHMARK_CAPTURE(BM_Controller, name##_gray16_##w##x##h, algorithm, true, false, w, h)   \
		->Unit(benchmark::kMicrosecond);                                                  \
	BENCHMARK_CAPTURE(BM_Controller, name##_gray16_##w##x##h/reference, algorithm, true,      \
			  false, w, h, true)                                                      \
		->Unit(benchmark::kMicrosecond)

#define AE_BENCH_CONTROLLER(name, algorithm)                  \
	AE_BENCH_CONTROLLER_AT(name, algorithm, 752, 480);    \
	AE_BENCH_CONTROLLER_AT(name, algorithm, 1280, 800);   \
	AE_BENCH_CONTROLLER_AT(name, algorithm, 1920, 1200)

/* …/reference_factor2 at 752×480: the reference loops on the 376-px working
 * image the factor rounded to 2 gave before (working-width=376 gives it now). */
#define AE_BENCH_CONTROLLER_FACTOR2(name, algorithm)                                             \
	BENCHMARK_CAPTURE(BM_Controller, name##_gray8_752x480/reference_factor2, algorithm, false, \
			  false, 752, 480, true, 376.0)                                            \
		->Unit(benchmark::kMicrosecond);                                                   \
	BENCHMARK_CAPTURE(BM_Controller, name##_gray16_752x480/reference_factor2, algorithm, true, \
			  false, 752, 480, true, 376.0)                                            \
		->Unit(benchmark::kMicrosecond)

/* …_full: working-width=0, the metric at full resolution (1280×800). */
#define AE_BENCH_CONTROLLER_FULL(name, algorithm)                                                \
	BENCHMARK_CAPTURE(BM_Controller, name##_gray8_1280x800_full, algorithm, false, false,    \
			  1280, 800, false, 0.0)                                                  \
		->Unit(benchmark::kMicrosecond);                                                  \
	BENCHMARK_CAPTURE(BM_Controller, name##_gray8_1280x800_full/reference, algorithm, false, \
			  false, 1280, 800, true, 0.0)                                            \
		->Unit(benchmark::kMicrosecond);                                                  \
	BENCHMARK_CAPTURE(BM_Controller, name##_gray16_1280x800_full, algorithm, true, false,    \
			  1280, 800, false, 0.0)                                                  \
		->Unit(benchmark::kMicrosecond);                                                  \
	BENCHMARK_CAPTURE(BM_Controller, name##_gray16_1280x800_full/reference, algorithm, true, \
			  false, 1280, 800, true, 0.0)                                            \
		->Unit(benchmark::kMicrosecond)

AE_BENCH_CONTROLLER(mean, autoexposure::Algorithm::Mean);
AE_BENCH_CONTROLLER(gamma_linear, autoexposure::Algorithm::GammaLinear);
AE_BENCH_CONTROLLER(gamma_nonlinear, autoexposure::Algorithm::GammaNonlinear);
AE_BENCH_CONTROLLER(gradient_ascent, autoexposure::Algorithm::GradientAscent);
AE_BENCH_CONTROLLER(noise_aware, autoexposure::Algorithm::NoiseAware);
AE_BENCH_CONTROLLER_FACTOR2(gamma_linear, autoexposure::Algorithm::GammaLinear);
AE_BENCH_CONTROLLER_FACTOR2(gamma_nonlinear, autoexposure::Algorithm::GammaNonlinear);
AE_BENCH_CONTROLLER_FULL(gamma_linear, autoexposure::Algorithm::GammaLinear);
AE_BENCH_CONTROLLER_FULL(gamma_nonlinear, autoexposure::Algorithm::GammaNonlinear);
AE_BENCH_CONTROLLER_FACTOR2(gradient_ascent, autoexposure::Algorithm::GradientAscent);
AE_BENCH_CONTROLLER_FACTOR2(noise_aware, autoexposure::Algorithm::NoiseAware);
/* detection-focus with a target in every frame (issue 4's budget: ≤ 0.5 ms at 1280×800). */
BENCHMARK_CAPTURE(BM_Controller, detection_focus_target_gray8_1280x800,
		  autoexposure::Algorithm::DetectionFocus, false, true)
	->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Controller, detection_focus_target_gray16_1280x800,
		  autoexposure::Algorithm::DetectionFocus, true, true)
	->Unit(benchmark::kMicrosecond);


/*
 * Each iteration pushes one 1920×1200 GRAY8 frame through autoexposure
 * (algorithm=mean, 30 fps caps) and takes the messages off the bus, as an
 * application's bus watch would. The frame is a gst_buffer_copy of a
 * prepared one: a new GstBuffer sharing the prepared memory (no pixel copy),
 * so no meta piles up from earlier pushes and the element meets every buffer
 * as it would a camera's. The harness sink drops the output. The actuator's
 * worker thread, writing the camera, shares the core under taskset and so
 * counts in the time.
 */
void BM_Element(benchmark::State &state, guint message_interval, Scene scene)
{
	level_buffers();
	/* Not at the start value the element would settle on, so preparing it is one write. */
	auto *camera = AE_PERF_CAMERA(g_object_new(AE_PERF_TYPE_CAMERA, "name", "camera",
						   "exposure", 5000.0, nullptr));
	gst_object_ref_sink(camera);

	GstElement *ae_element = gst_element_factory_make("autoexposure", nullptr);
	if (ae_element == nullptr) {
		state.SkipWithError("no autoexposure element (set GST_PLUGIN_PATH_1_0 to the plugin's directory)");
		gst_object_unref(camera);
		return;
	}
	gst_util_set_object_arg(G_OBJECT(ae_element), "algorithm", "mean");
	g_object_set(ae_element, "message-interval", message_interval, "source", camera, nullptr);
	GstBus *bus = gst_bus_new();
	gst_element_set_bus(ae_element, bus);

	GstHarness *h = gst_harness_new_with_element(ae_element, "sink", "src");
	gst_object_unref(ae_element);
	gst_harness_set_drop_buffers(h, TRUE);
	gchar *caps = g_strdup_printf("video/x-raw,format=GRAY8,width=%d,height=%d,framerate=%d/1",
				       kWidth, kHeight, kFps);
	gst_harness_set_src_caps_str(h, caps);
	g_free(caps);

	BusTally tally;
	guint64 n = 0;
	auto push = [&]() {
		GstBuffer *b = next_frame(scene, camera, n);
		GST_BUFFER_PTS(b) = gst_util_uint64_scale(n, GST_SECOND, kFps);
		GST_BUFFER_DURATION(b) = GST_SECOND / kFps;
		n++;
		const GstFlowReturn ret = gst_harness_push(h, b);
		drain_bus(bus, &tally);
		return ret;
	};

	/* Warm up: the actuator prepares the camera on its own thread, and only
	 * then does the controller run. Wait for its first write, then give the
	 * controller a second of frames to settle. */
	const gint64 deadline = g_get_monotonic_time() + 5 * G_USEC_PER_SEC;
	bool ok = true;
	while (ok && g_get_monotonic_time() < deadline) {
		ok = push() == GST_FLOW_OK;
		GST_OBJECT_LOCK(camera);
		const bool written = camera->writes > 0;
		GST_OBJECT_UNLOCK(camera);
		if (written)
			break;
		g_usleep(1000);
	}
	for (int i = 0; ok && i < kFps; i++)
		ok = push() == GST_FLOW_OK;
	GST_OBJECT_LOCK(camera);
	const guint64 writes0 = camera->writes;
	GST_OBJECT_UNLOCK(camera);
	if (!ok || writes0 == 0) {
		state.SkipWithError("the element did not drive the camera");
	} else {
		const BusTally tally0 = tally;
		for (auto _ : state) {
			if (push() != GST_FLOW_OK) {
				state.SkipWithError("push failed");
				break;
			}
		}
		/* Let the actuator finish what it was given before counting. */
		g_usleep(2000);
		GST_OBJECT_LOCK(camera);
		const guint64 writes = camera->writes - writes0;
		const double exposure_us = camera->exposure_us;
		GST_OBJECT_UNLOCK(camera);
		const double frames = static_cast<double>(state.iterations());
		state.counters["writes_per_frame"] = frames > 0 ? writes / frames : 0.0;
		state.counters["exposure_us"] = exposure_us;
		const guint64 msgs = tally.messages - tally0.messages;
		if (msgs > 0)
			state.counters["element_us"] =
				1e-3 * static_cast<double>(tally.process_ns - tally0.process_ns) / msgs;
		if (tally.warnings > 0)
			state.SkipWithError("the element posted warnings or errors");
		state.SetItemsProcessed(state.iterations());
		state.SetLabel(tally.state.empty() ? "" : "last state " + tally.state);
	}

	gst_harness_teardown(h);
	gst_object_unref(bus);
	gst_object_unref(camera);
}

BENCHMARK_CAPTURE(BM_Element, gray8_1920x1200_fixed_frame_messages_off, 0u, Scene::FixedFrame)
	->Unit(benchmark::kMicrosecond)->MeasureProcessCPUTime();
BENCHMARK_CAPTURE(BM_Element, gray8_1920x1200_fixed_frame_messages_every_frame, 1u, Scene::FixedFrame)
	->Unit(benchmark::kMicrosecond)->MeasureProcessCPUTime();
BENCHMARK_CAPTURE(BM_Element, gray8_1920x1200_steady_light_messages_off, 0u, Scene::SteadyLight)
	->Unit(benchmark::kMicrosecond)->MeasureProcessCPUTime();
BENCHMARK_CAPTURE(BM_Element, gray8_1920x1200_steady_light_messages_every_frame, 1u, Scene::SteadyLight)
	->Unit(benchmark::kMicrosecond)->MeasureProcessCPUTime();
BENCHMARK_CAPTURE(BM_Element, gray8_1920x1200_changing_light_messages_off, 0u, Scene::ChangingLight)
	->Unit(benchmark::kMicrosecond)->MeasureProcessCPUTime();
BENCHMARK_CAPTURE(BM_Element, gray8_1920x1200_changing_light_messages_every_frame, 1u, Scene::ChangingLight)
	->Unit(benchmark::kMicrosecond)->MeasureProcessCPUTime();

/* What the loop around the element costs on its own: copying a buffer header and dropping it. */
void BM_BufferCopyBaseline(benchmark::State &state)
{
	GstBuffer *src = level_buffers()[kLevels / 2];
	guint64 n = 0;
	for (auto _ : state) {
		GstBuffer *b = gst_buffer_copy(src);
		GST_BUFFER_PTS(b) = n++;
		benchmark::DoNotOptimize(b);
		gst_buffer_unref(b);
	}
}
BENCHMARK(BM_BufferCopyBaseline)->Unit(benchmark::kMicrosecond);

/* Loads the plugin from the build tree unless the environment says where it is. */
void default_plugin_environment()
{
	if (!g_getenv("GST_PLUGIN_PATH_1_0") && !g_getenv("GST_PLUGIN_PATH"))
		g_setenv("GST_PLUGIN_PATH_1_0", AE_PERF_PLUGIN_DIR, TRUE);
	if (!g_getenv("GST_PLUGIN_SYSTEM_PATH_1_0") && !g_getenv("GST_PLUGIN_SYSTEM_PATH"))
		g_setenv("GST_PLUGIN_SYSTEM_PATH_1_0", "", TRUE);
	if (!g_getenv("GST_REGISTRY_1_0") && !g_getenv("GST_REGISTRY"))
		g_setenv("GST_REGISTRY_1_0", AE_PERF_REGISTRY, TRUE);
}

} /* namespace */

int main(int argc, char **argv)
{
	default_plugin_environment();
	gst_init(&argc, &argv);
	benchmark::Initialize(&argc, argv);
	if (benchmark::ReportUnrecognizedArguments(argc, argv))
		return 1;
	benchmark::RunSpecifiedBenchmarks();
	benchmark::Shutdown();
	for (GstBuffer *b : level_buffers_made)
		gst_buffer_unref(b);
	return 0;
}
