/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * A rig of two GigE Vision fake cameras (arv-fake-gv-camera-0.8 -i
 * 127.0.0.1 and -i 127.0.0.2), for gige_namespace.sh --two-cameras, which
 * runs them and this client inside a private network namespace. Refuses to
 * run anywhere else (see ae_gige_client.cpp). Two
 *   aravissrc camera-name=CAMERA_IP do-timestamp=true num-buffers=60 exposure=1000
 *     ! video/x-raw,format=GRAY8,width=512,height=512
 *     ! autoexposure group=stereo gain-max=10 ! fakesink
 * in one pipeline: both run to EOS, both elements report 2 members and rig
 * decisions, each camera ends commanded its rig's last exposure, away from
 * the start, the two within 1 %. The
 * cameras run free on their own clocks, so frames pair with the nearest of
 * the other camera's; per-frame identity is not checked here.
 *
 *   ae_gige_rig_client CAMERA_IP_A CAMERA_IP_B
 *
 * Exit 0 pass, 1 fail, 2 bad usage, 77 (skip) when aravissrc is not installed.
 */
#include <cmath>
#include <cstdio>
#include <string>

#include <arpa/inet.h>
#include <gst/gst.h>

#include "aravis_loop.h"

namespace {

constexpr int kFrames = 60;
constexpr double kTimeoutS = 60.0;

struct Camera {
	unsigned messages = 0;
	guint members = 0;      /* the last message's */
	guint most_members = 0; /* the most any message gave */
	guint64 decision = 0;
	double rig_exposure_us = -1.0;
};

bool is_ipv4(const char *name)
{
	struct in_addr addr;
	return inet_pton(AF_INET, name, &addr) == 1;
}

} /* namespace */

int main(int argc, char **argv)
{
	if (argc != 3 || !is_ipv4(argv[1]) || !is_ipv4(argv[2])) {
		std::fprintf(stderr, "usage: %s CAMERA_IPV4_A CAMERA_IPV4_B (addresses: a name would "
				     "make Aravis discover devices)\n", argv[0]);
		return 2;
	}
	const int started = aravis_loop::start_gige_client(&argc, &argv);
	if (started >= 0)
		return started;
	for (int c = 1; c <= 2; c++)
		if (!aravis_loop::wait_for_camera(argv[c], 15.0))
			return 1;

	std::string desc;
	for (int c = 0; c < 2; c++) {
		gchar *part = g_strdup_printf(
			"aravissrc camera-name=%s do-timestamp=true num-buffers=%d exposure=1000 ! "
			"video/x-raw,format=GRAY8,width=512,height=512 ! "
			"autoexposure name=ae%d group=stereo gain-max=10 ! fakesink ",
			argv[1 + c], kFrames, c);
		desc += part;
		g_free(part);
	}
	GError *err = nullptr;
	GstElement *pipe = gst_parse_launch(desc.c_str(), &err);
	if (err || !pipe) {
		std::printf("FAIL: %s\n", err ? err->message : "parse failed");
		return 1;
	}
	Camera cam[2];
	bool eos = false;
	std::string error;
	gst_element_set_state(pipe, GST_STATE_PLAYING);
	GstBus *bus = gst_element_get_bus(pipe);
	const gint64 end = g_get_monotonic_time() + (gint64)(kTimeoutS * G_USEC_PER_SEC);
	while (!eos && error.empty()) {
		if (g_get_monotonic_time() > end) {
			error = "no EOS within the bound";
			break;
		}
		GstMessage *msg = gst_bus_timed_pop_filtered(bus, 100 * GST_MSECOND,
			(GstMessageType)(GST_MESSAGE_EOS | GST_MESSAGE_ERROR | GST_MESSAGE_WARNING |
					 GST_MESSAGE_ELEMENT));
		if (!msg)
			continue;
		const std::string source = GST_OBJECT_NAME(GST_MESSAGE_SRC(msg));
		switch (GST_MESSAGE_TYPE(msg)) {
		case GST_MESSAGE_EOS:
			eos = true;
			break;
		case GST_MESSAGE_ERROR:
		case GST_MESSAGE_WARNING: {
			GError *e = nullptr;
			if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ERROR) {
				gst_message_parse_error(msg, &e, nullptr);
				error = source + ": " + e->message;
			} else {
				gst_message_parse_warning(msg, &e, nullptr);
				std::printf("warning: %s: %s\n", source.c_str(), e->message);
			}
			g_error_free(e);
			break;
		}
		default: {
			const GstStructure *s = gst_message_get_structure(msg);
			if (!gst_structure_has_name(s, "autoexposure") || (source != "ae0" && source != "ae1"))
				break;
			Camera &c = cam[source == "ae1" ? 1 : 0];
			c.messages++;
			gst_structure_get_uint(s, "members", &c.members);
			c.most_members = MAX(c.most_members, c.members);
			gst_structure_get_uint64(s, "rig-decision", &c.decision);
			gst_structure_get_double(s, "rig-exposure", &c.rig_exposure_us);
			std::printf("%s: members %u, decision %" G_GUINT64_FORMAT ", rig %.1f us\n",
				    source.c_str(), c.members, c.decision, c.rig_exposure_us);
		}
		}
		gst_message_unref(msg);
	}
	double commanded[2] = {-1.0, -1.0};
	for (int c = 0; c < 2; c++) {
		gchar *name = g_strdup_printf("ae%d", c);
		GstElement *ae = gst_bin_get_by_name(GST_BIN(pipe), name);
		g_free(name);
		g_object_get(ae, "exposure", &commanded[c], NULL);
		gst_object_unref(ae);
	}
	gst_object_unref(bus);
	gst_element_set_state(pipe, GST_STATE_NULL);
	gst_object_unref(pipe);

	bool pass = true;
	auto check = [&](bool ok, const std::string &what) {
		if (!ok) {
			std::printf("FAIL: %s\n", what.c_str());
			pass = false;
		}
	};
	check(error.empty(), error);
	check(eos, "no EOS");
	for (int c = 0; c < 2; c++) {
		check(cam[c].messages >= kFrames / 2, "few messages from ae" + std::to_string(c));
		check(cam[c].most_members == 2, "ae" + std::to_string(c) + " not in a rig of 2");
		check(cam[c].decision > 1, "no rig decision for ae" + std::to_string(c));
		check(std::fabs(commanded[c] - cam[c].rig_exposure_us) <= 1.0,
		      "ae" + std::to_string(c) + " did not command the rig's exposure");
	}
	/* The camera that ends first leaves the other alone for its last
	 * frames (free-running cameras end apart): the rig may then move the
	 * other a little on its view alone (0.1 % seen), not away. */
	check(std::fabs(commanded[0] - commanded[1]) <= 0.01 * commanded[0],
	      "the cameras ended more than 1 % apart");
	check(std::fabs(commanded[0] - 1000.0) > 100.0, "the rig never moved from the start");
	std::printf("final: commanded %.1f / %.1f us, rig %.1f us, decision %" G_GUINT64_FORMAT
		    "; %s\n", commanded[0], commanded[1], cam[0].rig_exposure_us, cam[0].decision,
		    pass ? "PASS" : "FAIL");
	return pass ? 0 : 1;
}
