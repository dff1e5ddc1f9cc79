/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * The camera stops answering (issue 6, item 3): streams from the GigE Vision
 * fake camera through
 *   aravissrc camera-name=CAMERA_IP ! GRAY8 512×512 ! autoexposure ! fakesink
 * and, after 15 frames, kills the camera process (CAMERA_PID, started by
 * gige_namespace.sh in the same private network namespace) with
 * SIGKILL. Expects, each within a bounded time: an error message from the
 * pipeline, then the pipeline in NULL; and no crash on the way.
 *
 *   ae_gige_fault_client CAMERA_IPV4 CAMERA_PID
 *
 * Exit 0 on success, 1 on failure, 2 on bad use or when not inside a
 * namespace with only lo, 77 (skip) when aravissrc is not installed.
 */
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include <arpa/inet.h>
#include <arv.h>
#include <gst/gst.h>
#include <sys/types.h>

#include "aravis_loop.h"

namespace {

constexpr int kFramesBeforeKill = 15;
constexpr double kErrorWithin = 30.0;   /* s: aravissrc waits 2 s per frame */
constexpr int kStopWithin = 30;         /* s: GVCP writes to a dead camera time out */

struct Log {
	std::atomic<int> ae_messages{0};
	std::atomic<int> errors{0};
	GMutex lock;
	std::string errors_text, warnings_text;
};

GstBusSyncReply on_bus(GstBus *, GstMessage *m, gpointer data)
{
	auto *log = static_cast<Log *>(data);
	if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ELEMENT &&
			gst_structure_has_name(gst_message_get_structure(m), "autoexposure")) {
		log->ae_messages++;
	} else if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR || GST_MESSAGE_TYPE(m) == GST_MESSAGE_WARNING) {
		GError *err = nullptr;
		gchar *dbg = nullptr;
		const bool is_error = GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR;
		if (is_error)
			gst_message_parse_error(m, &err, &dbg);
		else
			gst_message_parse_warning(m, &err, &dbg);
		g_mutex_lock(&log->lock);
		(is_error ? log->errors_text : log->warnings_text) +=
				std::string(GST_OBJECT_NAME(GST_MESSAGE_SRC(m))) + ": " + err->message +
				(dbg ? std::string(" (") + dbg + ")" : "") + "\n";
		g_mutex_unlock(&log->lock);
		if (is_error)
			log->errors++;
		g_error_free(err);
		g_free(dbg);
	}
	/* A sync handler that drops a message owns it. */
	gst_message_unref(m);
	return GST_BUS_DROP;
}

template <typename F> bool wait_until(F cond, double seconds)
{
	const gint64 until = g_get_monotonic_time() + (gint64)(seconds * G_USEC_PER_SEC);
	while (!cond()) {
		if (g_get_monotonic_time() > until)
			return false;
		g_usleep(2000);
	}
	return true;
}

} /* namespace */

int main(int argc, char **argv)
{
	if (argc != 3) {
		std::fprintf(stderr, "usage: %s CAMERA_IPV4 CAMERA_PID\n", argv[0]);
		return 2;
	}
	const char *camera = argv[1];
	char *end = nullptr;
	const long pid = std::strtol(argv[2], &end, 10);
	struct in_addr addr;
	if (inet_pton(AF_INET, camera, &addr) != 1 || end == argv[2] || *end != '\0' || pid <= 1) {
		std::fprintf(stderr, "need an IPv4 camera address (a name would make Aravis discover "
												 "devices) and the camera's PID\n");
		return 2;
	}
	const int started = aravis_loop::start_gige_client(&argc, &argv);
	if (started >= 0)
		return started;
	if (!aravis_loop::wait_for_camera(camera, 15.0))
		return 1;

	gchar *desc = g_strdup_printf("aravissrc name=camera camera-name=%s do-timestamp=true "
																"! video/x-raw,format=GRAY8,width=512,height=512 "
																"! autoexposure name=ae ! fakesink sync=false",
																camera);
	GError *err = nullptr;
	GstElement *pipeline = gst_parse_launch(desc, &err);
	g_free(desc);
	if (pipeline == nullptr || err != nullptr) {
		std::printf("FAIL: cannot build the pipeline: %s\n", err ? err->message : "?");
		return 1;
	}
	Log log;
	g_mutex_init(&log.lock);
	GstBus *bus = gst_element_get_bus(pipeline);
	gst_bus_set_sync_handler(bus, on_bus, &log, nullptr);

	bool pass = true;
	auto check = [&](bool ok, const char *what) {
		if (!ok) {
			std::printf("FAIL: %s\n", what);
			pass = false;
		}
	};

	gst_element_set_state(pipeline, GST_STATE_PLAYING);
	const bool streaming = wait_until([&] { return log.ae_messages >= kFramesBeforeKill; }, 30);
	check(streaming, "fewer than 15 frames before the camera was to be killed");
	const int frames_before = log.ae_messages;

	/* Only the camera this test started, by its PID. */
	const gint64 t_kill = g_get_monotonic_time();
	if (streaming && kill((pid_t)pid, SIGKILL) != 0) {
		std::printf("FAIL: cannot kill the camera (pid %ld): %s\n", pid, std::strerror(errno));
		pass = false;
	}
	const bool got_error = streaming && wait_until([&] { return log.errors > 0; }, kErrorWithin);
	const double error_after_s = (g_get_monotonic_time() - t_kill) / 1e6;
	check(!streaming || got_error, "no error from the pipeline after the camera died");
	const int frames_after = log.ae_messages - frames_before;

	/* Shut down in a thread of its own: a deadlock fails, it does not hang. */
	std::atomic<bool> stopped{false};
	const gint64 t_stop = g_get_monotonic_time();
	std::thread stopper([&] {
		gst_element_set_state(pipeline, GST_STATE_NULL);
		stopped = true;
	});
	const bool stopped_in_time = wait_until([&] { return stopped.load(); }, kStopWithin);
	const double stop_s = (g_get_monotonic_time() - t_stop) / 1e6;
	if (!stopped_in_time) {
		std::printf("FAIL: set_state(NULL) still blocked after %d s (deadlock)\n", kStopWithin);
		std::fflush(stdout);
		std::_Exit(1);
	}
	stopper.join();

	g_mutex_lock(&log.lock);
	std::printf("%d frames before the kill, %d after; error %.1f s after the kill:\n%s", frames_before,
							frames_after, error_after_s, log.errors_text.c_str());
	std::printf("warnings:\n%s", log.warnings_text.empty() ? "(none)\n" : log.warnings_text.c_str());
	std::printf("pipeline in NULL %.1f s after the stop was asked\n", stop_s);
	if (got_error)
		check(log.errors_text.find("camera:") != std::string::npos,
					"the error does not come from the camera element");
	g_mutex_unlock(&log.lock);

	gst_bus_set_sync_handler(bus, nullptr, nullptr, nullptr);
	gst_object_unref(bus);
	gst_object_unref(pipeline);
	g_mutex_clear(&log.lock);
	std::printf("%s\n", pass ? "PASS" : "FAIL");
	return pass ? 0 : 1;
}
