/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "aravis_loop.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <arv.h>

namespace aravis_loop {

void add_system_plugins_to_environment()
{
	const char *system_dir = g_getenv("GST_PLUGIN_SYSTEM_DIR");
	if (system_dir != nullptr && *system_dir != '\0') {
		const char *path = g_getenv("GST_PLUGIN_PATH_1_0");
		std::string joined = path && *path ? std::string(path) + G_SEARCHPATH_SEPARATOR_S +
							      system_dir
						   : std::string(system_dir);
		g_setenv("GST_PLUGIN_PATH_1_0", joined.c_str(), TRUE);
	}
	/* A registry of its own: the other tests' registry holds only this
	 * build's plugin, and rewriting one file from both would make each
	 * side rescan. */
	const char *registry = g_getenv("GST_REGISTRY_1_0");
	if (registry != nullptr && *registry != '\0' && !g_str_has_suffix(registry, "-aravis.bin")) {
		std::string own = registry;
		if (g_str_has_suffix(registry, ".bin"))
			own.resize(own.size() - 4);
		own += "-aravis.bin";
		g_setenv("GST_REGISTRY_1_0", own.c_str(), TRUE);
	}
}

void enable_only_aravis_interface(const char *interface_id)
{
	const unsigned n = arv_get_n_interfaces();
	for (unsigned i = 0; i < n; i++) {
		const char *id = arv_get_interface_id(i);
		if (id == nullptr)
			continue;
		if (std::strcmp(id, interface_id) == 0)
			arv_enable_interface(id);
		else
			arv_disable_interface(id);
	}
}

/* Names of this network namespace's interfaces (not /sys/class/net, which
 * shows the namespace sysfs was mounted from). */
bool only_loopback(std::string *others)
{
	FILE *f = std::fopen("/proc/self/net/dev", "r");
	if (f == nullptr) {
		*others = "(cannot read /proc/self/net/dev)";
		return false;
	}
	char line[512];
	bool ok = true;
	int n = 0;
	while (std::fgets(line, sizeof line, f)) {
		if (n++ < 2)
			continue; /* two header lines */
		char *colon = std::strchr(line, ':');
		if (colon == nullptr)
			continue;
		*colon = '\0';
		char *name = line;
		while (*name == ' ')
			name++;
		if (std::strcmp(name, "lo") != 0) {
			ok = false;
			*others += std::string(others->empty() ? "" : " ") + name;
		}
	}
	std::fclose(f);
	return ok;
}

int start_gige_client(int *argc, char ***argv)
{
	std::string others;
	if (!only_loopback(&others)) {
		std::fprintf(stderr, "refusing to run outside a private network namespace "
				     "(interfaces besides lo: %s)\n", others.c_str());
		return 2;
	}
	add_system_plugins_to_environment();
	gst_init(argc, argv);
	enable_only_aravis_interface("GigEVision");
	GstElementFactory *f = gst_element_factory_find("aravissrc");
	if (f == nullptr) {
		std::printf("SKIP: aravissrc not available\n");
		return 77;
	}
	gst_object_unref(f);
	return -1;
}

bool wait_for_camera(const char *name, double seconds)
{
	const gint64 until = g_get_monotonic_time() + (gint64)(seconds * 1e6);
	GError *last = nullptr;
	while (g_get_monotonic_time() < until) {
		g_clear_error(&last);
		ArvCamera *cam = arv_camera_new(name, &last);
		if (cam != nullptr) {
			g_object_unref(cam);
			return true;
		}
		g_usleep(100000);
	}
	std::fprintf(stderr, "camera %s does not answer: %s\n", name, last ? last->message : "?");
	g_clear_error(&last);
	return false;
}

namespace {

int get_enum(GObject *obj, const char *name)
{
	if (g_object_class_find_property(G_OBJECT_GET_CLASS(obj), name) == nullptr)
		return -1;
	gint v = -1;
	g_object_get(obj, name, &v, NULL);
	return v;
}

bool read_record(const GstStructure *s, Record *r)
{
	guint64 frame = 0;
	const char *state = gst_structure_get_string(s, "state");
	if (!gst_structure_get_uint64(s, "frame", &frame) ||
	    !gst_structure_get_double(s, "mean", &r->mean) ||
	    !gst_structure_get_double(s, "exposure", &r->exposure_us) || state == nullptr)
		return false;
	r->frame = frame;
	r->state = state;
	if (!gst_structure_get_double(s, "requested-exposure", &r->requested_exposure_us))
		r->requested_exposure_us = r->exposure_us;
	if (!gst_structure_get_double(s, "gain", &r->gain))
		r->gain = 0.0;
	return true;
}

} /* namespace */

Result run(const Options &o)
{
	Result res;
	GstElement *pipeline = gst_pipeline_new("aravis-loop");
	GstElement *src = gst_element_factory_make("aravissrc", "camera");
	GstElement *filter = gst_element_factory_make("capsfilter", NULL);
	GstElement *ae = gst_element_factory_make("autoexposure", "ae");
	GstElement *sink = gst_element_factory_make("fakesink", NULL);
	if (!pipeline || !src || !filter || !ae || !sink) {
		res.error = std::string("missing element:") + (src ? "" : " aravissrc") +
			    (filter ? "" : " capsfilter") + (ae ? "" : " autoexposure") +
			    (sink ? "" : " fakesink");
		for (GstElement *e : {pipeline, src, filter, ae, sink})
			if (e)
				gst_object_unref(e);
		return res;
	}

	/* camera-name first: aravissrc opens the camera right there, and the
	 * writes below then reach it at once. */
	g_object_set(src, "camera-name", o.camera_name.c_str(), NULL);
	if (o.source_auto_on) {
		/* A user who left the camera's own loop on: with exposure-auto
		 * not off aravissrc skips its exposure write at caps time, so
		 * the start value also goes in through `features`. */
		gst_util_set_object_arg(G_OBJECT(src), "exposure-auto", "on");
		gst_util_set_object_arg(G_OBJECT(src), "gain-auto", "on");
		char features[64];
		g_snprintf(features, sizeof features, "ExposureTimeAbs=%.0f", o.start_exposure_us);
		g_object_set(src, "features", features, NULL);
	}
	g_object_set(src, "exposure", o.start_exposure_us, "num-buffers", o.num_buffers, NULL);
	/* Without do-timestamp aravissrc stamps frames with camera time since
	 * the acquisition started (during negotiation, in PAUSED) and GstBaseSrc
	 * holds every live buffer until that running time: each frame then
	 * reaches autoexposure late by however long the pipeline took to reach
	 * PLAYING (0 to 2 frame periods here, fixed for the whole run), which no
	 * control-delay can describe. */
	gboolean do_timestamp = o.do_timestamp;
	if (const char *env = g_getenv("AE_ARAVIS_DO_TIMESTAMP")) /* to reproduce the difference */
		do_timestamp = std::strcmp(env, "0") != 0;
	g_object_set(src, "do-timestamp", do_timestamp, NULL);

	GstCaps *caps = gst_caps_from_string(o.caps.c_str());
	if (caps == nullptr) {
		res.error = "bad caps: " + o.caps;
		for (GstElement *e : {pipeline, src, filter, ae, sink})
			gst_object_unref(e);
		return res;
	}
	g_object_set(filter, "caps", caps, NULL);
	gst_caps_unref(caps);

	/* Nothing else on autoexposure (its start exposure is the camera's
	 * own), as in a user's pipeline. */
	for (const auto &p : o.element_properties)
		gst_util_set_object_arg(G_OBJECT(ae), p.first.c_str(), p.second.c_str());
	std::optional<unsigned> control_delay = o.control_delay;
	const char *delay_env = g_getenv("AE_ARAVIS_CONTROL_DELAY");
	if (delay_env != nullptr && *delay_env != '\0')
		control_delay = (unsigned)std::strtoul(delay_env, nullptr, 10);
	if (control_delay)
		g_object_set(ae, "control-delay", *control_delay, NULL);
	g_object_set(sink, "sync", FALSE, NULL);

	gst_bin_add_many(GST_BIN(pipeline), src, filter, ae, sink, NULL);
	if (!gst_element_link_many(src, filter, ae, sink, NULL)) {
		res.error = "cannot link aravissrc ! capsfilter ! autoexposure ! fakesink";
		gst_object_unref(pipeline);
		return res;
	}

	/* The camera as the element finds it (aravissrc opened it above). */
	{
		ArvCamera *start_camera = nullptr;
		g_object_get(src, "camera", &start_camera, NULL);
		if (start_camera != nullptr) {
			GError *err = nullptr;
			res.started_camera_gain = arv_camera_get_gain(start_camera, &err);
			g_clear_error(&err);
			g_object_unref(start_camera);
		}
	}
	GstBus *bus = gst_element_get_bus(pipeline);
	if (gst_element_set_state(pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE)
		res.error = "the pipeline does not start";

	const gint64 deadline = g_get_monotonic_time() + (gint64)(o.timeout_s * 1e6);
	bool eos = false;
	while (res.error.empty() && !eos) {
		const gint64 left = deadline - g_get_monotonic_time();
		if (left <= 0) {
			res.error = "timed out after " + std::to_string(res.records.size()) + " messages";
			break;
		}
		GstMessage *msg = gst_bus_timed_pop_filtered(
			bus, (GstClockTime)left * GST_USECOND,
			(GstMessageType)(GST_MESSAGE_ELEMENT | GST_MESSAGE_ERROR | GST_MESSAGE_EOS |
					 GST_MESSAGE_WARNING));
		if (msg == nullptr)
			continue;
		switch (GST_MESSAGE_TYPE(msg)) {
		case GST_MESSAGE_ELEMENT: {
			const GstStructure *s = gst_message_get_structure(msg);
			Record r;
			if (GST_MESSAGE_SRC(msg) == GST_OBJECT(ae) &&
			    gst_structure_has_name(s, "autoexposure") && read_record(s, &r))
				res.records.push_back(r);
			break;
		}
		case GST_MESSAGE_WARNING:
		case GST_MESSAGE_ERROR: {
			GError *err = nullptr;
			gchar *dbg = nullptr;
			if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ERROR)
				gst_message_parse_error(msg, &err, &dbg);
			else
				gst_message_parse_warning(msg, &err, &dbg);
			std::string text = std::string(GST_OBJECT_NAME(GST_MESSAGE_SRC(msg))) + ": " +
					   (err ? err->message : "?") + (dbg ? std::string(" (") + dbg + ")" : "");
			if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ERROR)
				res.error = text;
			else
				res.warnings.push_back(text);
			g_clear_error(&err);
			g_free(dbg);
			break;
		}
		case GST_MESSAGE_EOS:
			eos = true;
			break;
		default:
			break;
		}
		gst_message_unref(msg);
	}

	/* Read back before the pipeline stops: aravissrc drops its camera in stop(). */
	ArvCamera *camera = nullptr;
	g_object_get(src, "camera", &camera, NULL);
	if (camera != nullptr) {
		/* The element's worker may still be writing the last request. */
		const gint64 settle_until = g_get_monotonic_time() + 2 * G_USEC_PER_SEC;
		for (;;) {
			GError *err = nullptr;
			g_object_get(ae, "exposure", &res.commanded_exposure_us, NULL);
			res.camera_exposure_us = arv_camera_get_exposure_time(camera, &err);
			g_clear_error(&err);
			if (std::fabs(res.camera_exposure_us - res.commanded_exposure_us) <= 1.0 ||
			    g_get_monotonic_time() > settle_until)
				break;
			g_usleep(20000);
		}
		GError *err = nullptr;
		arv_camera_get_exposure_time_bounds(camera, &res.camera_exposure_min_us,
						    &res.camera_exposure_max_us, &err);
		g_clear_error(&err);
		if (arv_camera_is_gain_auto_available(camera, nullptr)) {
			ArvAuto a = arv_camera_get_gain_auto(camera, &err);
			if (err == nullptr)
				res.camera_gain_auto = (int)a;
			g_clear_error(&err);
		}
	} else if (res.error.empty()) {
		res.error = "aravissrc has no camera at EOS";
	}
	guint delay = 0;
	g_object_get(ae, "target", &res.target, "control-delay", &delay, NULL);
	res.control_delay = delay;
	res.exposure_auto = get_enum(G_OBJECT(src), "exposure-auto");
	res.gain_auto = get_enum(G_OBJECT(src), "gain-auto");

	gst_element_set_state(pipeline, GST_STATE_NULL);
	res.stopped_exposure_auto = get_enum(G_OBJECT(src), "exposure-auto");
	res.stopped_gain_auto = get_enum(G_OBJECT(src), "gain-auto");
	if (camera != nullptr) {
		/* aravissrc has let go of it; the device object is still ours. */
		GError *err = nullptr;
		res.stopped_camera_exposure_us = arv_camera_get_exposure_time(camera, &err);
		g_clear_error(&err);
		res.stopped_camera_gain = arv_camera_get_gain(camera, &err);
		g_clear_error(&err);
		g_object_unref(camera);
	}
	gst_object_unref(bus);
	gst_object_unref(pipeline);
	res.ok = res.error.empty() && eos;
	return res;
}

Convergence analyse(const std::vector<Record> &records, double target, double tolerance,
		    size_t window)
{
	Convergence c;
	auto within = [&](size_t i) { return std::fabs(records[i].mean / target - 1.0) <= tolerance; };
	for (size_t i = 0; i < records.size(); i++) {
		if (within(i)) {
			c.first_within = (long)records[i].frame;
			break;
		}
	}
	for (size_t k = 0; k + window < records.size(); k++) {
		bool stays = true;
		for (size_t j = k; j <= k + window && stays; j++)
			stays = within(j);
		if (!stays)
			continue;
		c.settled_at = (long)records[k].frame;
		double lo = 1e300, hi = -1e300;
		for (size_t j = k + 1; j <= k + window; j++, c.window++) {
			lo = std::min(lo, records[j].mean);
			hi = std::max(hi, records[j].mean);
			c.max_abs_error = std::max(c.max_abs_error, std::fabs(records[j].mean / target - 1.0));
		}
		c.peak_to_peak = (hi - lo) / target;
		break;
	}
	if (!records.empty()) {
		c.final_mean = records.back().mean;
		c.final_exposure_us = records.back().exposure_us;
	}
	return c;
}

std::string format_records(const std::vector<Record> &records)
{
	std::string out;
	char line[160];
	for (const Record &r : records) {
		g_snprintf(line, sizeof line, "frame %3" G_GUINT64_FORMAT
			   "  mean %.4f  exposure %9.1f  requested %9.1f  gain %.2f  %s\n",
			   (guint64)r.frame, r.mean, r.exposure_us, r.requested_exposure_us, r.gain,
			   r.state.c_str());
		out += line;
	}
	return out;
}

} /* namespace aravis_loop */
