/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * Closed loop on Aravis's in-process fake camera (interface "Fake", camera
 * Fake_1; no network at all), through the pipelines users are given, with
 * the element's defaults (control-delay above all: issue 14):
 *   README:   aravissrc camera-name=Fake_1 do-timestamp=true ! video/x-raw,format=GRAY8
 *               ! autoexposure exposure-max=20000 gain-max=12 ! fakesink
 *   embed.py: aravissrc camera-name=Fake_1 do-timestamp=true num-buffers=100
 *               ! video/x-raw,format=GRAY8,width=512,height=512 ! autoexposure ! fakesink
 * Its image is pixel = clamp(((x+y+frame) mod 255) · (1 + gain + log10(exposure/10000))),
 * so the mean is 127 · (1 + log10(E/10 ms)) and the default target 0.4
 * (mean 102) lies near 6.35 ms; exposure changes show on the next frame.
 */
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <arv.h>
#include <gst/gst.h>
#include <gtest/gtest.h>

#include "aravis_loop.h"

using aravis_loop::Convergence;
using aravis_loop::Options;
using aravis_loop::Result;

namespace {

constexpr double kTolerance = 0.05;   /* settled: within 5 % of the target */
constexpr double kMaxWobble = 0.02;   /* then peak-to-peak under 2 % of the target */
constexpr long kSettleWithin = 15;    /* frames */
constexpr size_t kHoldFrames = 30;    /* frames checked after settling */
constexpr double kDefaultTarget = 0.4;

/* The README's aravissrc line, with the fake camera and fakesink. */
Options readme_pipeline(double start_us)
{
	Options o;
	o.caps = "video/x-raw,format=GRAY8";
	o.element_properties = {{"exposure-max", "20000"}, {"gain-max", "12"}};
	o.start_exposure_us = start_us;
	return o;
}

/* examples/embed.py --aravis-fake. */
Options embed_py_pipeline(double start_us)
{
	Options o;
	o.num_buffers = 100;
	o.start_exposure_us = start_us;
	return o;
}

class GstEnvironment : public ::testing::Environment
{
public:
	void SetUp() override
	{
		aravis_loop::add_system_plugins_to_environment();
		gst_init(nullptr, nullptr);
		/* Only the in-process fake: a name not found there must never
		 * reach GigE Vision discovery. */
		aravis_loop::enable_only_aravis_interface("Fake");
	}
};

::testing::Environment *const gst_environment =
	::testing::AddGlobalTestEnvironment(new GstEnvironment);

bool have_elements(std::string *missing)
{
	for (const char *name : {"aravissrc", "autoexposure", "fakesink", "capsfilter"}) {
		GstElementFactory *f = gst_element_factory_find(name);
		if (f == nullptr) {
			*missing = name;
			return false;
		}
		gst_object_unref(f);
	}
	return true;
}

#define SKIP_WITHOUT_ELEMENTS()                                                              \
	do {                                                                                 \
		std::string missing;                                                         \
		if (!have_elements(&missing))                                                \
			GTEST_SKIP() << "element " << missing << " not available (is "          \
				     << "GST_PLUGIN_SYSTEM_DIR set and libaravis-0.8-0 installed?)"; \
	} while (0)

void print_summary(const char *name, const Result &r, const Convergence &c)
{
	std::printf("[%s] control-delay %u, target %.3f; %zu frames; first within 5%% at frame %ld, "
		    "settled at frame %ld; next %zu frames: "
		    "max |error| %.2f %%, peak-to-peak %.2f %% of target; final mean %.4f at "
		    "%.1f us; commanded %.1f us, camera %.1f us (bounds %g..%g); "
		    "exposure-auto %d gain-auto %d camera GainAuto %d\n",
		    name, r.control_delay, r.target, r.records.size(), c.first_within, c.settled_at,
		    c.window, 100 * c.max_abs_error,
		    100 * c.peak_to_peak, c.final_mean, c.final_exposure_us,
		    r.commanded_exposure_us, r.camera_exposure_us, r.camera_exposure_min_us,
		    r.camera_exposure_max_us, r.exposure_auto, r.gain_auto, r.camera_gain_auto);
	for (const std::string &w : r.warnings)
		std::printf("[%s] warning: %s\n", name, w.c_str());
}

void expect_converged(const char *name, const Options &o)
{
	const Result r = aravis_loop::run(o);
	ASSERT_TRUE(r.ok) << r.error << "\n" << aravis_loop::format_records(r.records);
	const Convergence c = aravis_loop::analyse(r.records, r.target, kTolerance, kHoldFrames);
	print_summary(name, r, c);
	const std::string log = aravis_loop::format_records(r.records);

	ASSERT_GE(c.settled_at, 0) << "never settles within 5 % of the target\n" << log;
	EXPECT_LT(c.settled_at, kSettleWithin) << "settles too late\n" << log;
	ASSERT_EQ(c.window, kHoldFrames) << log;
	EXPECT_LE(c.peak_to_peak, kMaxWobble) << "oscillates after settling\n" << log;
	EXPECT_LE(c.max_abs_error, kTolerance) << "leaves the 5 % band after settling\n" << log;
	EXPECT_EQ(r.records.back().state, "converged") << log;

	/* The camera's own loops were turned off (0 = "off" in GstArvAuto and
	 * ARV_AUTO_OFF in the camera). */
	EXPECT_EQ(r.exposure_auto, 0) << "aravissrc exposure-auto not turned off";
	EXPECT_EQ(r.gain_auto, 0) << "aravissrc gain-auto not turned off";
	if (r.camera_gain_auto >= 0) {
		EXPECT_EQ(r.camera_gain_auto, (int)ARV_AUTO_OFF) << "camera GainAuto still on";
	}

	/* What the camera really runs with is what the element commanded
	 * (ExposureTimeAbs is whole µs on the fake camera). */
	EXPECT_GT(r.commanded_exposure_us, 0.0);
	EXPECT_NEAR(r.camera_exposure_us, r.commanded_exposure_us, 1.0);
	EXPECT_NEAR(r.camera_exposure_us, r.records.back().requested_exposure_us, 1.0);
	/* The real bounds were read from the camera, not aravissrc's −1..1e8. */
	EXPECT_DOUBLE_EQ(r.camera_exposure_min_us, 10.0);
	EXPECT_DOUBLE_EQ(r.camera_exposure_max_us, 1e7);

	/* Stopped, the camera is as it was found (restore-on-stop, the
	 * default): its own loops back on (2 = "on"), its exposure and gain
	 * back. */
	std::printf("[%s] after stop: exposure-auto %d gain-auto %d, camera %.1f us gain %.2f "
		    "(found at %.1f us gain %.2f)\n", name, r.stopped_exposure_auto,
		    r.stopped_gain_auto, r.stopped_camera_exposure_us, r.stopped_camera_gain,
		    o.start_exposure_us, r.started_camera_gain);
	if (o.source_auto_on) {
		EXPECT_EQ(r.stopped_exposure_auto, 2) << "aravissrc exposure-auto not put back";
		EXPECT_EQ(r.stopped_gain_auto, 2) << "aravissrc gain-auto not put back";
	}
	EXPECT_NEAR(r.stopped_camera_exposure_us, o.start_exposure_us, 1.0)
	    << "the camera's exposure not put back";
	EXPECT_NEAR(r.stopped_camera_gain, r.started_camera_gain, 1e-3)
	    << "the camera's gain not put back";
}

} /* namespace */

/* The moving ramp leaves the mean of a 512-wide frame unchanged: any wobble
 * seen in the loop tests comes from the loop, not from the camera. */
TEST(AravisFakeCamera, MeanIsSteadyAtFixedExposure)
{
	SKIP_WITHOUT_ELEMENTS();
	Options o;
	o.element_properties = {{"algorithm", "off"}};
	o.start_exposure_us = 6350.0;
	o.source_auto_on = false;
	o.num_buffers = 60;
	const Result r = aravis_loop::run(o);
	ASSERT_TRUE(r.ok) << r.error;
	ASSERT_GE(r.records.size(), 50u);
	double lo = 1.0, hi = 0.0;
	for (size_t i = 2; i < r.records.size(); i++) {
		lo = std::fmin(lo, r.records[i].mean);
		hi = std::fmax(hi, r.records[i].mean);
	}
	std::printf("[fixed 6350 us] mean %.4f..%.4f, peak-to-peak %.3f %% of target\n", lo, hi,
		    100 * (hi - lo) / kDefaultTarget);
	EXPECT_NEAR(lo, 101.46 / 255.0, 0.01);
	EXPECT_LE((hi - lo) / kDefaultTarget, 0.002) << aravis_loop::format_records(r.records);
}

/* The fake camera has GainRaw (0..10 steps), no Gain in dB: gain-units=auto
 * is raw there, and a step is what this measures (docs/elements.md): the
 * mean at 3000 us for raw gain 0..3, each step brighter than the last. */
TEST(AravisFakeCamera, GainRawStepsMeasured)
{
	SKIP_WITHOUT_ELEMENTS();
	std::vector<double> means;
	for (int raw = 0; raw <= 3; raw++) {
		Options o;
		o.element_properties = {{"algorithm", "off"}, {"gain", std::to_string(raw)}};
		o.start_exposure_us = 3000.0;
		o.source_auto_on = false;
		o.num_buffers = 12;
		const Result r = aravis_loop::run(o);
		ASSERT_TRUE(r.ok) << r.error;
		ASSERT_GE(r.records.size(), 8u);
		means.push_back(r.records.back().mean);
		std::printf("[GainRaw %d] mean %.4f at 3000 us, %+.2f dB from GainRaw 0\n", raw,
			    means.back(), 20.0 * std::log10(means.back() / means.front()));
		EXPECT_GT(means.back(), 0.0);
		if (raw > 0) {
			EXPECT_GT(means[raw], means[raw - 1] * 1.05) << "GainRaw " << raw;
		}
	}
}

/* From 1 ms, where the fake camera is black (mean 0). */
TEST(AravisFakeCamera, ReadmePipelineFromDarkStart)
{
	SKIP_WITHOUT_ELEMENTS();
	expect_converged("README, start 1000 us", readme_pipeline(1000.0));
}

/* From 1 s, where the fake camera is bright (mean 212, partly clipped); the
 * element clamps its start to exposure-max. */
TEST(AravisFakeCamera, ReadmePipelineFromBrightStart)
{
	SKIP_WITHOUT_ELEMENTS();
	expect_converged("README, start 1e6 us", readme_pipeline(1e6));
}

/* The README pipeline from 1 ms with control-delay=1, the fake camera's
 * real delay, set by hand: what a user who measured it would run. */
TEST(AravisFakeCamera, ReadmePipelineControlDelaySetFromDarkStart)
{
	SKIP_WITHOUT_ELEMENTS();
	Options o = readme_pipeline(1000.0);
	o.control_delay = 1;
	expect_converged("README control-delay=1, start 1000 us", o);
}

/* From 1 ms, through the pipeline of examples/embed.py --aravis-fake. */
TEST(AravisFakeCamera, EmbedPyPipelineFromDarkStart)
{
	SKIP_WITHOUT_ELEMENTS();
	expect_converged("embed.py, start 1000 us", embed_py_pipeline(1000.0));
}

/* The element clamps its start to the 40 ms frame period at 25 fps. */
TEST(AravisFakeCamera, EmbedPyPipelineFromBrightStart)
{
	SKIP_WITHOUT_ELEMENTS();
	expect_converged("embed.py, start 1e6 us", embed_py_pipeline(1e6));
}

/* Two aravissrc on Fake_1 (each opens its own in-process fake camera), their
 * autoexposure elements in one group: both must hear of each other
 * (members = 2) and end with one setting, read back from each camera. The
 * fake cameras run free, each on its own clock, so frames are paired with
 * the nearest of the other's, and identical settings frame by frame are
 * not checked here (test_rig_closed_loop does, on synchronised cameras). */
TEST(AravisFakeCamera, TwoFakeCamerasInOneRig)
{
	SKIP_WITHOUT_ELEMENTS();
	std::string desc;
	for (int c = 0; c < 2; c++)
		desc += "aravissrc name=cam" + std::to_string(c) +
			" camera-name=Fake_1 do-timestamp=true num-buffers=60 exposure=1000 ! "
			"video/x-raw,format=GRAY8,width=512,height=512 ! autoexposure name=ae" +
			std::to_string(c) + " group=fake-pair exposure-max=20000 gain-max=12 ! fakesink ";
	GError *err = nullptr;
	GstElement *pipe = gst_parse_launch(desc.c_str(), &err);
	ASSERT_NE(pipe, nullptr) << (err ? err->message : "parse failed");
	gst_element_set_state(pipe, GST_STATE_PLAYING);
	GstBus *bus = gst_element_get_bus(pipe);
	guint members[2] = {0, 0};
	double requested[2] = {0.0, 0.0};
	std::vector<std::string> problems;
	for (bool done = false; !done;) {
		GstMessage *msg = gst_bus_timed_pop_filtered(bus, 30 * GST_SECOND,
			(GstMessageType)(GST_MESSAGE_EOS | GST_MESSAGE_ERROR | GST_MESSAGE_ELEMENT));
		if (!msg) {
			problems.push_back("no EOS within 30 s");
			break;
		}
		if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ERROR) {
			GError *e = nullptr;
			gst_message_parse_error(msg, &e, nullptr);
			problems.push_back(e->message);
			g_error_free(e);
			done = true;
		} else if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_EOS) {
			done = true;
		} else {
			const GstStructure *s = gst_message_get_structure(msg);
			const int c = g_str_equal(GST_OBJECT_NAME(GST_MESSAGE_SRC(msg)), "ae1") ? 1 : 0;
			if (gst_structure_has_name(s, "autoexposure")) {
				gst_structure_get_uint(s, "members", &members[c]);
				gst_structure_get_double(s, "requested-exposure", &requested[c]);
			}
		}
		gst_message_unref(msg);
	}
	/* Read back before the pipeline stops (aravissrc drops its camera in
	 * stop()), once the elements' workers have written the last request. */
	double camera_us[2] = {0.0, 0.0};
	for (int c = 0; c < 2; c++) {
		GstElement *src = gst_bin_get_by_name(GST_BIN(pipe), ("cam" + std::to_string(c)).c_str());
		ArvCamera *camera = nullptr;
		g_object_get(src, "camera", &camera, NULL);
		const gint64 settle_until = g_get_monotonic_time() + 2 * G_USEC_PER_SEC;
		while (camera != nullptr) {
			GError *e = nullptr;
			camera_us[c] = arv_camera_get_exposure_time(camera, &e);
			g_clear_error(&e);
			if (std::fabs(camera_us[c] - requested[c]) <= 1.0 ||
			    g_get_monotonic_time() > settle_until)
				break;
			g_usleep(20000);
		}
		if (camera != nullptr)
			g_object_unref(camera);
		gst_object_unref(src);
	}
	gst_object_unref(bus);
	gst_element_set_state(pipe, GST_STATE_NULL);
	gst_object_unref(pipe);
	ASSERT_TRUE(problems.empty()) << problems.front();
	std::printf("[rig] members %u/%u, requested %.1f/%.1f us, cameras %.1f/%.1f us\n",
		    members[0], members[1], requested[0], requested[1], camera_us[0], camera_us[1]);
	EXPECT_EQ(members[0], 2u);
	EXPECT_EQ(members[1], 2u);
	/* The last messages may be a decision apart (the fake cameras are not
	 * synchronised); the cameras hold whole µs. */
	EXPECT_NEAR(requested[0], requested[1], 1.0);
	EXPECT_EQ(camera_us[0], camera_us[1]);
	EXPECT_NEAR(camera_us[0], requested[0], 1.0);
	EXPECT_NEAR(camera_us[1], requested[1], 1.0);
	EXPECT_NE(requested[0], 1000.0); /* it did drive them */
}
