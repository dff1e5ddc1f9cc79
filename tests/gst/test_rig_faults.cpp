/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * A rig's faults through the element (issue 20, item 3): two hdrsimsrc
 * cameras on the two halves of the built-in room, their autoexposure
 * elements in group "stereo", not live and paced by their sinks' clock so
 * that frame n of each has one timestamp. While both play, one camera
 * renegotiates to another size, is set to NULL and removed, is unlinked
 * from its sink, or has its group changed and later set back. The other
 * camera must go on to its end within a bound, still decided for (the rig
 * counts its instants on), with one warning; a camera that joins again
 * takes the rig's settings within a few frames, frame for frame the same
 * as the other's. Without a fault (the defaults) there is no warning and
 * both take one setting on every frame.
 */
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <gst/gst.h>
#include <gtest/gtest.h>

#include "gst/autoexposure/frame-settings-meta.h"

#include "../faults/system_plugins.h"

namespace {

constexpr int kFrames = 90;
constexpr int kFaultAt = 20;   /* camera 1's frame at which the fault is made */
constexpr int kRejoinAt = 45;  /* ... and, for the group, set back */
/* Frames for a camera that joins again to take the rig's settings: its
 * join, one decision, hdrsimsrc's control delay, the loop's pairing. */
constexpr int kAdoptWithin = 10;
constexpr int kTimeoutS = 40; /* 90 frames at 30 fps take 3 s */
constexpr GstClockTime kPeriod = GST_SECOND / 30;

struct Shot {
	GstClockTime pts = GST_CLOCK_TIME_NONE;
	double exposure_us = 0.0;
	double gain_db = 0.0;
	int width = 0;
};

struct Camera {
	std::vector<Shot> shots;
	/* From its autoexposure element's last message. */
	guint members = 0;
	guint64 instants = 0;
	std::string group;
	bool has_group = false;
	std::vector<std::pair<std::string, guint>> groups_seen; /* group, members */

	bool seen_alone_in(const std::string &g) const
	{
		return std::find(groups_seen.begin(), groups_seen.end(), std::make_pair(g, 1u)) !=
		       groups_seen.end();
	}
};

struct RigRun {
	std::mutex mutex; /* shots are added in the streaming threads */
	Camera cam[2];
	std::vector<std::string> warnings;
	std::vector<std::string> errors; /* with the element's name */
	bool eos = false;
	double seconds = 0.0;

	int shots(int c)
	{
		std::lock_guard<std::mutex> lock(mutex);
		return static_cast<int>(cam[c].shots.size());
	}
};

struct Handoff {
	RigRun *run;
	int camera;
};

void on_handoff(GstElement *, GstBuffer *buf, GstPad *pad, gpointer data)
{
	auto *h = static_cast<Handoff *>(data);
	Shot s;
	s.pts = GST_BUFFER_PTS(buf);
	if (GstAeFrameSettingsMeta *m = gst_buffer_get_ae_frame_settings_meta(buf)) {
		s.exposure_us = m->exposure_us;
		s.gain_db = m->gain_db;
	}
	if (GstCaps *caps = gst_pad_get_current_caps(pad)) {
		gst_structure_get_int(gst_caps_get_structure(caps, 0), "width", &s.width);
		gst_caps_unref(caps);
	}
	std::lock_guard<std::mutex> lock(h->run->mutex);
	h->run->cam[h->camera].shots.push_back(s);
}

std::string caps_of(int width, int height)
{
	char caps[160];
	std::snprintf(caps, sizeof caps,
		      "video/x-raw,format=GRAY8,width=%d,height=%d,framerate=30/1", width, height);
	return caps;
}

/* What is done to the pipeline once camera @p camera has given @p at frames. */
struct Fault {
	int at = kFaultAt;
	std::function<void(GstElement *pipe)> act;
	int camera = 1;
};

/* How the cameras run. */
struct CameraSetup {
	/* Live sources, timestamped by the clock (a camera started later is in
	 * another phase): pairs are the nearest frames. Else not live, paced by
	 * the sinks: frame n of each has one timestamp. */
	bool live = false;
	/* Camera 1 stays in NULL until a fault starts it (start_camera1()). */
	bool hold_camera1 = false;
};

const char *const kCamera1[] = {"ae1", "cam1", "caps1", "sink1"};

GstElement *by_name(GstElement *pipe, const char *name)
{
	return gst_bin_get_by_name(GST_BIN(pipe), name); /* a new reference */
}

void set_property_string(GstElement *pipe, const char *element, const char *property,
			 const char *value)
{
	GstElement *e = by_name(pipe, element);
	g_object_set(e, property, value, NULL);
	gst_object_unref(e);
}

/* Camera 1's elements out of the pipeline (set to NULL first), @p names in order. */
void remove_elements(GstElement *pipe, const std::vector<const char *> &names)
{
	for (const char *name : names) {
		GstElement *e = by_name(pipe, name);
		gst_element_set_locked_state(e, TRUE);
		gst_element_set_state(e, GST_STATE_NULL);
		gst_bin_remove(GST_BIN(pipe), e);
		gst_object_unref(e);
	}
}

/* No field of an autoexposure message NaN or infinite, the mean within 0..1. */
void check_message(const GstStructure *s, const std::string &source, RigRun *run)
{
	for (int i = 0; i < gst_structure_n_fields(s); i++) {
		const char *field = gst_structure_nth_field_name(s, i);
		double v = 0.0;
		if (gst_structure_get_double(s, field, &v) && !std::isfinite(v))
			run->errors.push_back(source + ": message field " + field + " is not finite");
	}
	double mean = 0.0;
	if (gst_structure_get_double(s, "mean", &mean) && (mean < 0.0 || mean > 1.0))
		run->errors.push_back(source + ": mean " + std::to_string(mean) + " outside 0..1");
}

/* Camera 1's elements to NULL, kept there while the pipeline plays. */
void stop_camera1(GstElement *pipe)
{
	/* The element first: the rig hears of it before it misses a frame. */
	for (const char *name : kCamera1) {
		GstElement *e = by_name(pipe, name);
		gst_element_set_locked_state(e, TRUE);
		gst_element_set_state(e, GST_STATE_NULL);
		gst_object_unref(e);
	}
}

/* Camera 1's elements to the pipeline's state, downstream first. */
void start_camera1(GstElement *pipe)
{
	for (const char *name : {"sink1", "ae1", "caps1", "cam1"}) {
		GstElement *e = by_name(pipe, name);
		gst_element_set_locked_state(e, FALSE);
		gst_element_sync_state_with_parent(e);
		gst_object_unref(e);
	}
}

void run_rig(RigRun *run, const std::vector<Fault> &faults, const CameraSetup &setup = {})
{
	std::string desc;
	for (int c = 0; c < 2; c++) {
		gchar *part = g_strdup_printf(
			"hdrsimsrc name=cam%d view=\"%s\" seed=%d exposure=300 is-live=%s "
			"num-buffers=%d ! capsfilter name=caps%d caps=\"%s\" ! "
			"autoexposure name=ae%d group=stereo ! "
			"fakesink name=sink%d signal-handoffs=true sync=true processing-deadline=0 %s",
			c, c == 0 ? "0,0,0.5,1" : "0.5,0,0.5,1", 3 + c, setup.live ? "true" : "false",
			kFrames, c, caps_of(320, 240).c_str(), c, c,
			/* A live sink started later has nothing to preroll on. */
			setup.live ? "async=false " : "");
		desc += part;
		g_free(part);
	}
	GError *err = nullptr;
	GstElement *pipe = gst_parse_launch(desc.c_str(), &err);
	if (err) { /* an element missing: a pipeline without it may still come back */
		ADD_FAILURE() << err->message;
		g_error_free(err);
		if (pipe)
			gst_object_unref(pipe);
		return;
	}
	ASSERT_NE(pipe, nullptr);
	Handoff handoff[2] = {{run, 0}, {run, 1}};
	for (int c = 0; c < 2; c++) {
		gchar *name = g_strdup_printf("sink%d", c);
		GstElement *sink = by_name(pipe, name);
		g_free(name);
		g_signal_connect(sink, "handoff", G_CALLBACK(on_handoff), &handoff[c]);
		gst_object_unref(sink);
	}
	if (setup.hold_camera1)
		for (const char *name : kCamera1) {
			GstElement *e = by_name(pipe, name);
			gst_element_set_locked_state(e, TRUE);
			gst_object_unref(e);
		}
	const auto t0 = std::chrono::steady_clock::now();
	gst_element_set_state(pipe, GST_STATE_PLAYING);
	GstBus *bus = gst_element_get_bus(pipe);
	std::size_t next_fault = 0;
	for (;;) {
		const double seconds =
			std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
		if (seconds > kTimeoutS) {
			run->errors.push_back("no EOS within the bound");
			break;
		}
		/* Faults are made here, not in a streaming thread. */
		while (next_fault < faults.size() &&
		       run->shots(faults[next_fault].camera) >= faults[next_fault].at)
			faults[next_fault++].act(pipe);
		GstMessage *msg = gst_bus_timed_pop_filtered(bus, 20 * GST_MSECOND,
			(GstMessageType)(GST_MESSAGE_EOS | GST_MESSAGE_ERROR | GST_MESSAGE_WARNING |
					 GST_MESSAGE_ELEMENT));
		if (!msg)
			continue;
		const GstMessageType type = GST_MESSAGE_TYPE(msg);
		const std::string source = GST_OBJECT_NAME(GST_MESSAGE_SRC(msg));
		if (type == GST_MESSAGE_ERROR || type == GST_MESSAGE_WARNING) {
			GError *e = nullptr;
			gchar *debug = nullptr;
			if (type == GST_MESSAGE_ERROR)
				gst_message_parse_error(msg, &e, &debug);
			else
				gst_message_parse_warning(msg, &e, &debug);
			(type == GST_MESSAGE_ERROR ? run->errors : run->warnings)
				.push_back(source + ": " + e->message + (debug ? std::string(" (") + debug + ")" : ""));
			g_error_free(e);
			g_free(debug);
		} else if (type == GST_MESSAGE_ELEMENT) {
			const GstStructure *s = gst_message_get_structure(msg);
			if (gst_structure_has_name(s, "autoexposure"))
				check_message(s, source, run);
			if (gst_structure_has_name(s, "autoexposure") && (source == "ae0" || source == "ae1")) {
				Camera &cam = run->cam[source == "ae1" ? 1 : 0];
				cam.has_group = gst_structure_has_field(s, "group");
				cam.group = cam.has_group ? gst_structure_get_string(s, "group") : "";
				gst_structure_get_uint(s, "members", &cam.members);
				gst_structure_get_uint64(s, "rig-instants", &cam.instants);
				if (cam.has_group &&
				    std::find(cam.groups_seen.begin(), cam.groups_seen.end(),
					      std::make_pair(cam.group, cam.members)) == cam.groups_seen.end())
					cam.groups_seen.emplace_back(cam.group, cam.members);
			}
		}
		const bool eos = type == GST_MESSAGE_EOS;
		gst_message_unref(msg);
		if (eos) {
			run->eos = true;
			break;
		}
	}
	run->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
	gst_object_unref(bus);
	gst_element_set_state(pipe, GST_STATE_NULL);
	gst_object_unref(pipe);
}

/* Camera 1's frames whose settings differ from camera 0's frame of their
 * instant (the nearest timestamp, within half a period), by index; from
 * frame @p from on a frame without one there is a failure. */
std::vector<bool> apart(RigRun &run, int from = 0)
{
	std::lock_guard<std::mutex> lock(run.mutex);
	const std::vector<Shot> &a = run.cam[0].shots, &b = run.cam[1].shots;
	std::vector<bool> differs;
	for (std::size_t i = 0; i < b.size(); i++) {
		auto same_time = std::find_if(a.begin(), a.end(), [&](const Shot &s) {
			const GstClockTime d = s.pts > b[i].pts ? s.pts - b[i].pts : b[i].pts - s.pts;
			return d <= kPeriod / 2;
		});
		if (static_cast<int>(i) >= from) {
			EXPECT_NE(same_time, a.end()) << "frame " << i;
		}
		differs.push_back(same_time == a.end() || same_time->exposure_us != b[i].exposure_us ||
				  same_time->gain_db != b[i].gain_db);
	}
	return differs;
}

/* The camera in the rig again from camera 1's frame @p joined on takes the
 * rig's settings within kAdoptWithin frames, both keep one to the end. */
void expect_adopts(RigRun &run, int joined)
{
	const std::vector<bool> differs = apart(run, joined);
	int from = static_cast<int>(differs.size());
	while (from > 0 && !differs[static_cast<std::size_t>(from - 1)])
		from--;
	std::printf("in the rig again from frame %d, one setting from frame %d on\n", joined, from);
	EXPECT_LE(from, joined + kAdoptWithin);
	EXPECT_LT(from, static_cast<int>(differs.size()));
}

/* Camera 0 went on to its end, within the bound, decided for to the end. */
void expect_camera0_went_on(RigRun &run)
{
	EXPECT_TRUE(run.eos);
	EXPECT_EQ(run.shots(0), kFrames);
	/* Every instant from the fault on was decided, with or without camera 1. */
	EXPECT_GE(run.cam[0].instants, guint64(kFrames - 5));
}

/* Live cameras run on their own threads and clock: on a loaded machine a
 * camera may start or run more than max-wait frames behind the other, which
 * the rig warns of (once per time). Such warnings are allowed here, and the
 * pipeline's own about the latency of a live branch caught half restarted. */
bool warns_of_lag(const std::string &w)
{
	return w.find("sent no frame") != std::string::npos ||
	       w.find("after its instant was decided") != std::string::npos ||
	       w.find("Impossible to configure latency") != std::string::npos;
}

/* Exactly one warning has @p what (empty: none), the others are of lag. */
void expect_live_warnings(const RigRun &run, const std::string &what)
{
	int one = 0;
	for (const std::string &w : run.warnings) {
		if (!what.empty() && w.find(what) != std::string::npos)
			one++;
		else if (!warns_of_lag(w))
			ADD_FAILURE() << "warning: " << w;
	}
	EXPECT_EQ(one, what.empty() ? 0 : 1) << what;
	EXPECT_LE(run.warnings.size(), 4u);
}

/* @p what is in exactly one warning, and there is no other. */
void expect_one_warning(const RigRun &run, const std::string &what)
{
	ASSERT_EQ(run.warnings.size(), 1u) << (run.warnings.empty() ? "" : run.warnings.back());
	EXPECT_NE(run.warnings[0].find(what), std::string::npos) << run.warnings[0];
}

TEST(RigFaults, WithoutAFaultBothTakeOneSettingAndNoWarning)
{
	RigRun run;
	run_rig(&run, {});
	for (const std::string &e : run.errors)
		ADD_FAILURE() << e;
	EXPECT_TRUE(run.warnings.empty()) << run.warnings.front();
	expect_camera0_went_on(run);
	EXPECT_EQ(run.shots(1), kFrames);
	EXPECT_EQ(run.cam[0].members, 2u);
	for (bool d : apart(run))
		EXPECT_FALSE(d);
}

TEST(RigFaults, ACameraThatRenegotiatesLeavesAndJoinsAgain)
{
	RigRun run;
	run_rig(&run, {{kFaultAt, [](GstElement *pipe) {
				GstElement *caps = by_name(pipe, "caps1");
				GstCaps *smaller = gst_caps_from_string(caps_of(160, 120).c_str());
				g_object_set(caps, "caps", smaller, NULL);
				gst_caps_unref(smaller);
				gst_object_unref(caps);
			}}});
	for (const std::string &e : run.errors)
		ADD_FAILURE() << e;
	expect_camera0_went_on(run);
	ASSERT_EQ(run.shots(1), kFrames);
	EXPECT_EQ(run.cam[1].shots.back().width, 160) << "the caps did not change";
	expect_one_warning(run, "caps changed");
	EXPECT_EQ(run.cam[0].members, 2u);
	EXPECT_EQ(run.cam[1].members, 2u);
	expect_adopts(run, kFaultAt);
}

TEST(RigFaults, ACameraSetToNullLeavesTheOtherGoingOn)
{
	RigRun run;
	run_rig(&run, {{kFaultAt, [](GstElement *pipe) {
				stop_camera1(pipe);
				remove_elements(pipe, {"ae1", "cam1", "caps1", "sink1"});
			}}});
	for (const std::string &e : run.errors)
		ADD_FAILURE() << e;
	expect_camera0_went_on(run);
	EXPECT_LT(run.shots(1), kFrames);
	expect_one_warning(run, "stopped");
	EXPECT_EQ(run.cam[0].members, 1u);
}

TEST(RigFaults, ACameraUnlinkedFromItsSinkLeavesTheOtherGoingOn)
{
	RigRun run;
	run_rig(&run, {{kFaultAt, [](GstElement *pipe) {
				GstElement *ae = by_name(pipe, "ae1");
				GstElement *sink = by_name(pipe, "sink1");
				gst_element_unlink(ae, sink);
				gst_object_unref(ae);
				gst_object_unref(sink);
				/* Without its sink the pipeline's EOS is camera 0's alone. */
				remove_elements(pipe, {"sink1"});
			}}});
	/* Camera 1's source stops with not-linked: its error, nobody else's. */
	for (const std::string &e : run.errors)
		EXPECT_EQ(e.rfind("cam1: ", 0), 0u) << e;
	expect_camera0_went_on(run);
	expect_one_warning(run, "sent no frame");
	EXPECT_EQ(run.cam[0].members, 1u);
}

TEST(RigFaults, AGroupChangedWhilePlayingLeavesAndJoinsAgainAdoptingTheRig)
{
	RigRun run;
	run_rig(&run, {{kFaultAt, [](GstElement *pipe) {
				set_property_string(pipe, "ae1", "group", "solo");
			}},
		       {kRejoinAt, [](GstElement *pipe) {
				set_property_string(pipe, "ae1", "group", "stereo");
			}}});
	for (const std::string &e : run.errors)
		ADD_FAILURE() << e;
	expect_camera0_went_on(run);
	ASSERT_EQ(run.shots(1), kFrames);
	expect_one_warning(run, "group changed");
	EXPECT_EQ(run.cam[1].group, "stereo");
	EXPECT_EQ(run.cam[0].members, 2u);
	EXPECT_EQ(run.cam[1].members, 2u);
	expect_adopts(run, kRejoinAt);
	/* Meanwhile it was alone in its own rig, and camera 0 alone in "stereo". */
	EXPECT_TRUE(run.cam[1].seen_alone_in("solo"));
	EXPECT_TRUE(run.cam[0].seen_alone_in("stereo"));
}

/* The camera whose controller decides (the first to join) leaves and comes back. */
TEST(RigFaults, TheLeadCameraChangingGroupLeavesTheOtherGoingOn)
{
	RigRun run;
	run_rig(&run, {{kFaultAt, [](GstElement *pipe) {
				set_property_string(pipe, "ae0", "group", "solo");
			}, 0},
		       {kRejoinAt, [](GstElement *pipe) {
				set_property_string(pipe, "ae0", "group", "stereo");
			}, 0}});
	for (const std::string &e : run.errors)
		ADD_FAILURE() << e;
	EXPECT_TRUE(run.eos);
	EXPECT_EQ(run.shots(0), kFrames);
	EXPECT_EQ(run.shots(1), kFrames);
	EXPECT_GE(run.cam[1].instants, guint64(kFrames - 5));
	expect_one_warning(run, "group changed");
	EXPECT_TRUE(run.cam[0].seen_alone_in("solo"));
	EXPECT_TRUE(run.cam[1].seen_alone_in("stereo"));
	EXPECT_EQ(run.cam[0].members, 2u);
	expect_adopts(run, kRejoinAt);
}

/* Live cameras: camera 1 stops, then starts again (a new phase); it takes
 * the rig's settings again. It ends before camera 0 (warned of as lag). */
TEST(RigFaults, ALiveCameraRestartedAdoptsTheRigsSettings)
{
	RigRun run;
	int restarted_at = 0;
	CameraSetup live;
	live.live = true;
	run_rig(&run,
		{{kFaultAt, [](GstElement *pipe) { stop_camera1(pipe); }, 0},
		 {kFaultAt + 15, [&](GstElement *pipe) {
			  restarted_at = run.shots(1);
			  GstElement *cam = by_name(pipe, "cam1");
			  g_object_set(cam, "num-buffers", 40, NULL);
			  gst_object_unref(cam);
			  start_camera1(pipe);
		  }, 0}},
		live);
	for (const std::string &e : run.errors)
		ADD_FAILURE() << e;
	expect_camera0_went_on(run);
	EXPECT_EQ(run.shots(1), restarted_at + 40);
	expect_live_warnings(run, "stopped");
	expect_adopts(run, restarted_at);
}

/* A live camera started while the other plays joins and takes the rig's settings. */
TEST(RigFaults, ALiveCameraStartedLaterAdoptsTheRigsSettings)
{
	RigRun run;
	CameraSetup later;
	later.live = true;
	later.hold_camera1 = true;
	run_rig(&run,
		{{kFaultAt, [](GstElement *pipe) {
			  GstElement *cam = by_name(pipe, "cam1");
			  g_object_set(cam, "num-buffers", 50, NULL);
			  gst_object_unref(cam);
			  start_camera1(pipe);
		  }, 0}},
		later);
	for (const std::string &e : run.errors)
		ADD_FAILURE() << e;
	expect_camera0_went_on(run);
	EXPECT_EQ(run.shots(1), 50);
	/* Its end, before camera 0's, is warned of, and any lag. */
	expect_live_warnings(run, "");
	expect_adopts(run, 0);
}

} /* namespace */

int main(int argc, char **argv)
{
	add_system_plugins(); /* capsfilter, fakesink */
	gst_init(&argc, &argv);
	::testing::InitGoogleTest(&argc, argv);
	return RUN_ALL_TESTS();
}
