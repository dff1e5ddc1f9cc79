/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * The closed loop against the GigE Vision fake camera (arv-fake-gv-camera-0.8
 * -i 127.0.0.1), for gige_namespace.sh, which runs both inside a
 * private network namespace. Refuses to run anywhere else: opening a camera
 * that does not answer makes Aravis fall back to discovery, which broadcasts
 * on every network interface. The pipeline is examples/pipelines.sh
 * aravis-fake's, with the element's defaults (control-delay above all):
 *   aravissrc camera-name=CAMERA_IP do-timestamp=true num-buffers=60
 *     ! video/x-raw,format=GRAY8,width=512,height=512 ! autoexposure gain-max=10 ! fakesink
 * (the example's message-interval=5 left out: the checks need every frame).
 *
 *   ae_gige_client CAMERA_IP START_EXPOSURE_US
 *
 * Prints every frame and a summary; exit 0 when the loop converged (settled
 * within 5 % of the target before frame 15, then under 2 % of the target
 * peak-to-peak for 30 frames, aravissrc's auto modes off, the camera's
 * exposure equal to the commanded one), 1 when not, 77 (skip) when aravissrc
 * is not installed.
 */
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <arpa/inet.h>
#include <arv.h>
#include <gst/gst.h>

#include "aravis_loop.h"

namespace {

constexpr long kSettleWithin = 15; /* frames */
constexpr size_t kHoldFrames = 30;

} /* namespace */

int main(int argc, char **argv)
{
	if (argc != 3) {
		std::fprintf(stderr, "usage: %s CAMERA_IPV4 START_EXPOSURE_US\n", argv[0]);
		return 2;
	}
	const char *camera = argv[1];
	const double start_us = std::atof(argv[2]);
	struct in_addr addr;
	if (inet_pton(AF_INET, camera, &addr) != 1) {
		std::fprintf(stderr, "camera name must be an IPv4 address (a name would make "
				     "Aravis discover devices): %s\n", camera);
		return 2;
	}
	const int started = aravis_loop::start_gige_client(&argc, &argv);
	if (started >= 0)
		return started;

	if (!aravis_loop::wait_for_camera(camera, 15.0))
		return 1;

	aravis_loop::Options o;
	o.camera_name = camera;
	o.start_exposure_us = start_us;
	o.element_properties = {{"gain-max", "10"}};
	o.num_buffers = 60;
	const aravis_loop::Result r = aravis_loop::run(o);
	std::fputs(aravis_loop::format_records(r.records).c_str(), stdout);
	for (const std::string &w : r.warnings)
		std::printf("warning: %s\n", w.c_str());
	if (!r.ok) {
		std::printf("FAIL: %s\n", r.error.c_str());
		return 1;
	}
	const aravis_loop::Convergence c = aravis_loop::analyse(r.records, r.target, 0.05, kHoldFrames);
	std::printf("start %.0f us, control-delay %u, target %.3f: %zu frames; first within 5%% at "
		    "frame %ld, settled at frame %ld; next %zu frames: "
		    "max |error| %.2f %%, peak-to-peak %.2f %% of target; final mean %.4f at %.1f us; "
		    "commanded %.1f us, camera %.1f us; exposure-auto %d gain-auto %d\n",
		    start_us, r.control_delay, r.target, r.records.size(), c.first_within, c.settled_at,
		    c.window, 100 * c.max_abs_error,
		    100 * c.peak_to_peak, c.final_mean, c.final_exposure_us, r.commanded_exposure_us,
		    r.camera_exposure_us, r.exposure_auto, r.gain_auto);

	bool pass = true;
	auto check = [&](bool ok, const char *what) {
		if (!ok) {
			std::printf("FAIL: %s\n", what);
			pass = false;
		}
	};
	check(c.settled_at >= 0 && c.settled_at < kSettleWithin,
	      "does not settle within 5 % of the target in 15 frames");
	check(c.window == kHoldFrames, "fewer than 30 frames after settling");
	check(c.peak_to_peak <= 0.02, "peak-to-peak over 2 % of the target after convergence");
	check(c.max_abs_error <= 0.05, "left the 5 % band after convergence");
	check(r.exposure_auto == 0 && r.gain_auto == 0, "aravissrc exposure-auto/gain-auto not off");
	check(std::fabs(r.camera_exposure_us - r.commanded_exposure_us) <= 1.0,
	      "camera exposure differs from the commanded one");
	std::printf("%s\n", pass ? "PASS" : "FAIL");
	return pass ? 0 : 1;
}
