/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * Closed loop on an Aravis camera: aravissrc ! caps ! autoexposure ! fakesink,
 * the element's "autoexposure" bus messages collected frame by frame, and
 * the convergence criteria the integration tests apply to them. Shared by the
 * in-process fake-camera gtest and the GigE Vision fake-camera client.
 */
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <gst/gst.h>

namespace aravis_loop {

/* Adds the system plugin directory (GST_PLUGIN_SYSTEM_DIR, exported by the
 * test environment) to GST_PLUGIN_PATH_1_0 so aravissrc and fakesink are
 * found next to this build's plugin, and gives these tests their own registry
 * file. Call before gst_init. */
void add_system_plugins_to_environment();

/* Only the named Aravis interface stays enabled, so opening a camera by name
 * can never fall back to another interface's discovery (GigE Vision discovery
 * broadcasts on every network interface). */
void enable_only_aravis_interface(const char *interface_id);

/* TRUE when this network namespace has no interface but lo; the others'
 * names in *others. The GigE Vision clients refuse to run anywhere else:
 * opening a camera that does not answer makes Aravis fall back to
 * discovery, which broadcasts on every interface. */
bool only_loopback(std::string *others);

/* The start every GigE Vision client shares: refuses to run unless lo is
 * the only interface (2, said on stderr), then gst_init with the system
 * plugins and only the GigEVision interface enabled, and 77 (skip, said on
 * stdout) without aravissrc; -1 when the client is to go on. */
int start_gige_client(int *argc, char ***argv);

/* Opens and closes @name until it answers, for at most @seconds. */
bool wait_for_camera(const char *name, double seconds);

struct Options {
	std::string camera_name = "Fake_1";
	/* Between aravissrc and autoexposure; the in-process fake camera
	 * sends 512×512 when the caps leave the size open. */
	std::string caps = "video/x-raw,format=GRAY8,width=512,height=512";
	double start_exposure_us = 1000.0;
	/* aravissrc's own exposure-auto / gain-auto left "on" before the start
	 * (the camera starts at start_exposure_us through `features`): the
	 * element must turn them off. */
	bool source_auto_on = true;
	/* aravissrc do-timestamp (see run()): TRUE for closed-loop control. */
	bool do_timestamp = true;
	/* autoexposure's properties as a user sets them, name and value as in
	 * a gst-launch line ("exposure-max", "20000"); anything not named
	 * keeps the element's default, as it does for a user. */
	std::vector<std::pair<std::string, std::string>> element_properties;
	/* Unset: the element's default, which is what users run. Environment
	 * AE_ARAVIS_CONTROL_DELAY overrides it, to check a test against a
	 * delay set by hand. */
	std::optional<unsigned> control_delay;
	int num_buffers = 70;
	/* Whole-run limit; the loop stops with an error past it. */
	double timeout_s = 60.0;
};

struct Record {
	std::uint64_t frame = 0;
	double exposure_us = 0.0; /* what the element paired the frame with */
	double requested_exposure_us = 0.0;
	double gain = 0.0;
	double mean = 0.0; /* 0..1 */
	std::string state;
};

struct Result {
	bool ok = false;     /* the pipeline ran to EOS without error */
	std::string error;   /* why not */
	std::vector<Record> records;
	std::vector<std::string> warnings;
	/* Read back at EOS, before the pipeline stops. */
	double target = -1.0;                /* autoexposure "target" (0..1 of full scale) */
	unsigned control_delay = 0;          /* autoexposure "control-delay" in force */
	int exposure_auto = -1;              /* aravissrc "exposure-auto" enum value */
	int gain_auto = -1;                  /* aravissrc "gain-auto" enum value */
	int camera_gain_auto = -1;           /* ArvAuto from the camera, -1: not available */
	double commanded_exposure_us = -1.0; /* autoexposure "exposure" */
	double camera_exposure_us = -1.0;    /* arv_camera_get_exposure_time */
	double camera_exposure_min_us = -1.0;
	double camera_exposure_max_us = -1.0;
	/* Read once the pipeline is back in NULL: what the element left. */
	int stopped_exposure_auto = -1;
	int stopped_gain_auto = -1;
	double stopped_camera_exposure_us = -1.0;
	double stopped_camera_gain = -1.0;
	double started_camera_gain = -1.0;   /* arv_camera_get_gain before PLAYING */
};

Result run(const Options &options);

struct Convergence {
	long first_within = -1;   /* first frame within the tolerance, -1: never */
	long settled_at = -1;     /* first frame from which the mean stays within the
				   * tolerance for the whole window after it, -1: never */
	size_t window = 0;        /* frames checked after settled_at */
	double max_abs_error = 0; /* largest |mean/target - 1| in that window */
	double peak_to_peak = 0;  /* (max - min) / target in that window */
	double final_mean = 0;
	double final_exposure_us = 0;
};

/* Settling: settled_at is the first frame k with frames k .. k + window all
 * within @tolerance of @target (the usual settling-time definition; a pass
 * through the band during the transient does not count); the window is the
 * @window frames after k. */
Convergence analyse(const std::vector<Record> &records, double target, double tolerance,
		    size_t window);

/* One line per record, for failure logs. */
std::string format_records(const std::vector<Record> &records);

} /* namespace aravis_loop */
