/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * Two hdrsimsrc cameras in one pipeline looking at the two halves of one
 * scene (view=0,0,0.5,1 and view=0.5,0,0.5,1), their autoexposure elements
 * in one group. The cameras are synchronised as a stereo pair is: not live,
 * both paced by their sinks' clock (sync=true), so frame n of each has one
 * timestamp. Every frame pair must be taken with identical settings (read
 * from each frame's settings meta), and from frame 30 on the joint metric of
 * the settings taken must be ≥ 95 % of the joint oracle (for `mean`: the
 * joint mean within 5 % of the target). The joint metric is the rig's: the
 * method's metric on both views stacked (RigMosaic), averaged over noise
 * draws of the still scene; the oracle is the best over a log sweep of the
 * exposure value (shutter up to the frame period, then gain). A markdown
 * table compares each camera's metric at the rig's setting with the best it
 * could reach alone (its own oracle).
 */
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <gst/gst.h>
#include <gtest/gtest.h>

#include "markdown_table.h"
#include "scene_spec.h"
#include "autoexposure/controller.h"
#include "autoexposure/sim/rig_oracle.h"
#include "gst/autoexposure/frame-settings-meta.h"

#include "../faults/system_plugins.h"

using namespace autoexposure;

namespace {

constexpr int kWidth = 320;
constexpr int kHeight = 240;
constexpr int kFps = 15; /* a period long enough for a loaded CI machine */
constexpr int kFrames = 60;
constexpr int kConvergeWithin = 30;
constexpr double kMinRatio = 0.95;
constexpr double kTarget = 0.4; /* autoexposure's default */
constexpr double kStartUs = 300.0;
constexpr int kNoiseFrames = 4;
constexpr int kSweepSteps = 64;
constexpr double kFocus = 0.5; /* hdrsimsrc's: the scene sharp */
const NormalizedRect kViews[2] = {{0.0, 0.0, 0.5, 1.0}, {0.5, 0.0, 0.5, 1.0}};

MarkdownTable *table = add_markdown_table(
	"| scene | algorithm | camera | alone: best EV (µs) | alone: metric | rig: EV (µs) | "
	"rig: metric | rig / alone |\n|---|---|---|---|---|---|---|---|");

struct Shot {
	GstClockTime pts = GST_CLOCK_TIME_NONE;
	ExposureSettings settings;
};

struct RigRun {
	std::vector<Shot> shots[2];
	unsigned members = 0;      /* the most any message gave */
	unsigned last_members[2] = {0, 0}; /* each element's last message's */
	bool has_group_field = false;
	std::string group;
	std::vector<std::string> errors;
	std::vector<std::string> warnings;
};

void on_handoff(GstElement *, GstBuffer *buf, GstPad *, gpointer data)
{
	auto *shots = static_cast<std::vector<Shot> *>(data);
	Shot s;
	s.pts = GST_BUFFER_PTS(buf);
	s.settings.focus = kFocus;
	if (GstAeFrameSettingsMeta *m = gst_buffer_get_ae_frame_settings_meta(buf)) {
		s.settings.exposure_us = m->exposure_us;
		s.settings.gain_db = m->gain_db;
	}
	shots->push_back(s);
}

/* Per camera: its frames and what its autoexposure element gets besides. */
struct CameraSetup {
	int frames = kFrames;
	std::string properties = "group=stereo";
};

RigRun run_rig(const std::string &scene, const char *algorithm,
	       const CameraSetup (&setup)[2] = {CameraSetup(), CameraSetup()})
{
	std::string desc;
	for (int c = 0; c < 2; c++) {
		gchar *part = g_strdup_printf(
			"hdrsimsrc name=cam%d scene=\"%s\" view=\"%s\" seed=%d exposure=%f "
			"is-live=false num-buffers=%d ! "
			"video/x-raw,format=GRAY8,width=%d,height=%d,framerate=%d/1 ! "
			"autoexposure name=ae%d %s algorithm=%s ! "
			"fakesink name=sink%d signal-handoffs=true sync=true ",
			c, scene.c_str(), kViews[c].to_string().c_str(), 3 + c, kStartUs,
			setup[c].frames, kWidth, kHeight, kFps, c, setup[c].properties.c_str(),
			algorithm, c);
		desc += part;
		g_free(part);
	}
	RigRun run;
	GError *err = nullptr;
	GstElement *pipe = gst_parse_launch(desc.c_str(), &err);
	if (!pipe) {
		run.errors.push_back(err ? err->message : "parse failed");
		g_clear_error(&err);
		return run;
	}
	for (int c = 0; c < 2; c++) {
		gchar *name = g_strdup_printf("sink%d", c);
		GstElement *sink = gst_bin_get_by_name(GST_BIN(pipe), name);
		g_free(name);
		g_signal_connect(sink, "handoff", G_CALLBACK(on_handoff), &run.shots[c]);
		gst_object_unref(sink);
	}
	gst_element_set_state(pipe, GST_STATE_PLAYING);
	GstBus *bus = gst_element_get_bus(pipe);
	for (;;) {
		GstMessage *msg = gst_bus_timed_pop_filtered(bus, 60 * GST_SECOND,
			(GstMessageType)(GST_MESSAGE_EOS | GST_MESSAGE_ERROR | GST_MESSAGE_WARNING |
					 GST_MESSAGE_ELEMENT));
		if (!msg) {
			run.errors.push_back("no EOS within 60 s");
			break;
		}
		const GstMessageType type = GST_MESSAGE_TYPE(msg);
		if (type == GST_MESSAGE_ERROR || type == GST_MESSAGE_WARNING) {
			GError *e = nullptr;
			if (type == GST_MESSAGE_ERROR)
				gst_message_parse_error(msg, &e, nullptr);
			else
				gst_message_parse_warning(msg, &e, nullptr);
			(type == GST_MESSAGE_ERROR ? run.errors : run.warnings).push_back(e->message);
			g_error_free(e);
		} else if (type == GST_MESSAGE_ELEMENT) {
			const GstStructure *s = gst_message_get_structure(msg);
			guint members = 0;
			const int camera =
				g_str_equal(GST_OBJECT_NAME(GST_MESSAGE_SRC(msg)), "ae1") ? 1 : 0;
			if (gst_structure_has_name(s, "autoexposure") &&
			    gst_structure_get_uint(s, "members", &members)) {
				run.members = std::max(run.members, members);
				run.last_members[camera] = members;
				run.group = gst_structure_get_string(s, "group");
			}
			if (gst_structure_has_name(s, "autoexposure") &&
			    gst_structure_has_field(s, "group"))
				run.has_group_field = true;
		}
		const bool done = type == GST_MESSAGE_EOS || type == GST_MESSAGE_ERROR;
		gst_message_unref(msg);
		if (done)
			break;
	}
	gst_object_unref(bus);
	gst_element_set_state(pipe, GST_STATE_NULL);
	gst_object_unref(pipe);
	return run;
}

/* With AE_CLOSED_LOOP_TRACE set: every frame pair of @p run. */
void trace(const RigRun &run)
{
	if (!g_getenv("AE_CLOSED_LOOP_TRACE"))
		return;
	const std::size_t n = std::max(run.shots[0].size(), run.shots[1].size());
	for (std::size_t i = 0; i < n; i++) {
		std::printf("frame %2zu:", i);
		for (int c = 0; c < 2; c++)
			if (i < run.shots[c].size())
				std::printf("  pts %.1f ms %.1f µs %.2f dB", run.shots[c][i].pts / 1e6,
					    run.shots[c][i].settings.exposure_us,
					    run.shots[c][i].settings.gain_db);
		std::printf("\n");
	}
}

/* The rig's view of a still scene: both cameras rendered as the element sees them. */
sim::RigOracle rig_scene(const std::string &spec, Algorithm algorithm)
{
	std::string error;
	std::shared_ptr<const sim::SceneSource> whole(sim::SceneSource::open(spec, &error));
	if (!whole)
		throw std::runtime_error(error);
	ExposureLimits limits;
	limits.exposure_max_us = 1e6 / kFps;
	return sim::RigOracle(whole, {std::begin(kViews), std::end(kViews)}, kWidth, kHeight, 3,
			      algorithm, limits, kNoiseFrames, kFocus);
}

struct Case {
	Scene scene;
	Algorithm algorithm;
};

class RigClosedLoop : public ::testing::TestWithParam<Case>
{
};

TEST_P(RigClosedLoop, BothCamerasTakeOneSettingAndReachTheJointOracle)
{
	const Case &c = GetParam();
	std::string why;
	const std::string spec = scene_spec(c.scene, &why);
	if (spec.empty())
		GTEST_SKIP() << why;
	const char *name = algorithm_name(c.algorithm);
	const RigRun run = run_rig(spec, name);
	ASSERT_TRUE(run.errors.empty()) << run.errors.front();
	EXPECT_EQ(run.group, "stereo");
	EXPECT_EQ(run.members, 2u);
	for (const std::string &w : run.warnings)
		ADD_FAILURE() << "warning: " << w;
	ASSERT_EQ(run.shots[0].size(), std::size_t(kFrames));
	ASSERT_EQ(run.shots[1].size(), std::size_t(kFrames));

	trace(run);
	for (int i = 0; i < kFrames; i++) {
		const ExposureSettings &a = run.shots[0][i].settings, &b = run.shots[1][i].settings;
		ASSERT_EQ(run.shots[0][i].pts, run.shots[1][i].pts) << "frame " << i;
		EXPECT_EQ(a.exposure_us, b.exposure_us) << "frame " << i;
		EXPECT_EQ(a.gain_db, b.gain_db) << "frame " << i;
	}

	sim::RigOracle scene = rig_scene(spec, c.algorithm);
	double joint_best = 0.0;
	const double joint_ev = scene.oracle(-1, kSweepSteps, &joint_best);
	double worst = 1e300;
	for (int i = kConvergeWithin; i < kFrames; i++) {
		const double r = scene.ratio(scene.metric(run.shots[0][i].settings, -1), joint_best);
		worst = std::min(worst, r);
	}
	const ExposureSettings final_settings = run.shots[0][kFrames - 1].settings;
	EXPECT_GE(worst, kMinRatio) << "joint oracle EV " << joint_ev << " µs, metric "
				    << joint_best << "; final EV "
				    << exposure_value_us(final_settings) << " µs";

	for (int cam = 0; cam < 2; cam++) {
		double alone = 0.0;
		const double alone_ev = scene.oracle(cam, kSweepSteps, &alone);
		const double in_rig = scene.metric(final_settings, cam);
		char row[512];
		std::snprintf(row, sizeof row, "| %s | %s | %s | %.0f | %.4g | %.0f | %.4g | %.2f |",
			      c.scene.name, name, cam == 0 ? "left half" : "right half", alone_ev,
			      alone, exposure_value_us(final_settings), in_rig,
			      scene.ratio(in_rig, alone));
		table->add_row(row);
	}
	char row[512];
	std::snprintf(row, sizeof row, "| %s | %s | both (joint) | %.0f | %.4g | %.0f | %.4g | %.2f |",
		      c.scene.name, name, joint_ev, joint_best, exposure_value_us(final_settings),
		      scene.metric(final_settings, -1), worst);
	table->add_row(row);
}

/* The defaults (mean) on the built-in room beside a gradient method on it and
 * on real HDR scenes. */
const Case kCases[] = {
	{{"builtin", nullptr}, Algorithm::Mean},
	{{"builtin", nullptr}, Algorithm::GradientAscent},
	{{"Desk", "hdr/openexr/ScanLines/Desk.exr"}, Algorithm::Mean},
	{{"Desk", "hdr/openexr/ScanLines/Desk.exr"}, Algorithm::GradientAscent},
};

std::string case_name(const ::testing::TestParamInfo<Case> &info)
{
	std::string n = std::string(info.param.scene.name) + "_" +
			algorithm_name(info.param.algorithm);
	std::replace(n.begin(), n.end(), '-', '_');
	return n;
}

INSTANTIATE_TEST_SUITE_P(Scenes, RigClosedLoop, ::testing::ValuesIn(kCases), case_name);

/* The defaults beside the rig: no group, each camera alone, no rig fields. */
TEST(RigElement, WithoutAGroupEachCameraIsAlone)
{
	const CameraSetup alone[2] = {{kFrames, ""}, {kFrames, ""}};
	const RigRun run = run_rig("builtin:default", "mean", alone);
	ASSERT_TRUE(run.errors.empty()) << run.errors.front();
	EXPECT_FALSE(run.has_group_field);
	ASSERT_EQ(run.shots[0].size(), std::size_t(kFrames));
	ASSERT_EQ(run.shots[1].size(), std::size_t(kFrames));
	/* The halves differ by 2× in brightness: alone they settle apart. */
	const double r = run.shots[1].back().settings.exposure_us /
			 run.shots[0].back().settings.exposure_us;
	EXPECT_GT(std::fabs(std::log(r)), std::log(1.3)) << r;
}

/* A camera 1 EV less sensitive: its shutter is twice the other's on every frame. */
TEST(RigElement, AnExposureOffsetDoublesOneCamerasShutter)
{
	const CameraSetup setup[2] = {{kFrames, "group=stereo"},
				      {kFrames, "group=stereo exposure-offset=1"}};
	const RigRun run = run_rig("builtin:default", "mean", setup);
	ASSERT_TRUE(run.errors.empty()) << run.errors.front();
	trace(run);
	ASSERT_EQ(run.shots[0].size(), std::size_t(kFrames));
	ASSERT_EQ(run.shots[1].size(), std::size_t(kFrames));
	/* Both start at their own 300 µs; from the first frame the rig's first
	 * decision reaches (within a few frames) the shutters differ by 2×. */
	int first = 0;
	while (first < kFrames && run.shots[0][first].settings.exposure_us == kStartUs &&
	       run.shots[1][first].settings.exposure_us == kStartUs)
		first++;
	EXPECT_LE(first, 5);
	for (int i = first; i < kFrames; i++) {
		const ExposureSettings &a = run.shots[0][i].settings, &b = run.shots[1][i].settings;
		EXPECT_NEAR(b.exposure_us, 2.0 * a.exposure_us, 1e-6 * a.exposure_us) << "frame " << i;
		EXPECT_EQ(a.gain_db, b.gain_db) << "frame " << i;
	}
}

/* One camera stops after 15 frames: the other goes on to the end, warned once. */
TEST(RigElement, AStoppedCameraLeavesTheOtherGoingOn)
{
	const CameraSetup setup[2] = {{kFrames, "group=stereo"}, {15, "group=stereo"}};
	const RigRun run = run_rig("builtin:default", "mean", setup);
	ASSERT_TRUE(run.errors.empty()) << run.errors.front();
	EXPECT_EQ(run.shots[0].size(), std::size_t(kFrames));
	EXPECT_EQ(run.shots[1].size(), 15u);
	ASSERT_EQ(run.warnings.size(), 1u);
	EXPECT_NE(run.warnings[0].find("sent no frame"), std::string::npos) << run.warnings[0];
	EXPECT_EQ(run.last_members[0], 1u);
	/* Alone now, the rig meters its brighter half only: it darkens. */
	EXPECT_LT(exposure_value_us(run.shots[0][kFrames - 1].settings),
		  0.85 * exposure_value_us(run.shots[0][14].settings));
}

} /* namespace */

int main(int argc, char **argv)
{
	add_system_plugins(); /* capsfilter, fakesink */
	gst_init(&argc, &argv);
	::testing::InitGoogleTest(&argc, argv);
	return RUN_ALL_TESTS();
}
