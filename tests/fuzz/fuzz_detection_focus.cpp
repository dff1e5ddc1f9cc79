/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * An autoexposure-detections event through detection-focus, the way the
 * element takes it: gst_ae_detections_event_parse(), the element's
 * DetectionStore (boxes into fractions of the sender's frame), then the
 * controller metering frames of another size with those targets. The
 * first bytes give the frame size (2..640 × 2..480), the mask's enlarge,
 * blur and working width and the frame count (1..3); the rest is the
 * event's structure string. Each frame must take bounded time (a box far
 * past the frame once took 18 s), and give a finite metric in [0, 1]; the
 * mask lies in [0, 1], zero outside its support, inside the frame.
 */
#include <gst/gst.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "autoexposure/controller.h"
#include "autoexposure/metering.h"
#include "autoexposure/target_mask.h"
#include "detection_store.h"
#include "fuzz_input.h"
#include "gst_fuzz.h"

namespace ae = autoexposure;

extern "C" int LLVMFuzzerInitialize(int *argc, char ***argv)
{
	gst_fuzz_init(argc, argv);
	return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
	FuzzInput in(data, size);
	const int width = static_cast<int>(in.range(2, 640));
	const int height = static_cast<int>(in.range(2, 480));
	const double enlarge = 1.0 + in.range(0, 300) / 100.0;
	const double blur = in.range(0, 200) / 100.0;
	const double working = in.range(16, 320);
	const int frames = static_cast<int>(in.range(1, 3));
	const std::string text = in.rest();

	GstStructure *s = gst_structure_from_string(text.c_str(), nullptr);
	if (s == nullptr)
		return 0;
	GstEvent *event = gst_event_new_custom(GST_EVENT_CUSTOM_UPSTREAM, s);
	GstAeDetections d;
	const gboolean ok = gst_ae_detections_event_parse(event, &d, nullptr);
	gst_event_unref(event);
	if (!ok)
		return 0;
	DetectionStore store;
	store.update(d);
	gst_ae_detections_clear(&d);
	const ae::TargetList targets = store.fresh(GST_CLOCK_TIME_NONE, GST_CLOCK_TIME_NONE);

	std::string error;
	std::unique_ptr<ae::Controller> c =
		ae::create_controller(ae::Algorithm::DetectionFocus, &error);
	FUZZ_CHECK(c != nullptr);
	FUZZ_CHECK(c->parameters().set(
		{{"enlarge", enlarge}, {"blur", blur}, {"working-width", working}}, &error));
	c->configure(ae::ExposureLimits(), ae::ExposureSettings{1000.0, 0.0});

	/* A bright frame with a dark square in its middle. */
	std::vector<std::uint8_t> pixels(static_cast<std::size_t>(width) * height);
	for (int y = 0; y < height; y++)
		for (int x = 0; x < width; x++)
			pixels[static_cast<std::size_t>(y) * width + x] =
				(x > width / 3 && x < 2 * width / 3 && y > height / 3 &&
				 y < 2 * height / 3) ? 20 : 200;
	const ae::ImageView view = ae::ImageView::gray8(pixels.data(), width, height, width);
	const ae::MeteringSpec spec;

	/* Generous for a sanitized, coverage-instrumented build on a loaded
	 * machine; one target's mask is bounded by the frame. */
	const double limit_s = 2.0 + 0.5 * targets.size();
	for (int f = 0; f < frames; f++) {
		ae::FrameContext frame;
		frame.frame = f;
		frame.image = &view;
		frame.taken_with = ae::ExposureSettings{1000.0, 0.0};
		frame.metering = &spec;
		frame.meter = ae::meter(view, spec);
		frame.targets = &targets;
		const auto t0 = std::chrono::steady_clock::now();
		const ae::ControllerOutput out = c->process(frame);
		const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
					 .count();
		if (!(took < limit_s)) {
			std::fprintf(stderr, "frame %d of %dx%d took %.2f s with %zu targets\n", f,
				     width, height, took, targets.size());
			FUZZ_CHECK(took < limit_s);
		}
		FUZZ_CHECK(std::isfinite(out.metric) && out.metric >= 0.0 && out.metric <= 1.0);
	}

	/* The mask itself, at the frame's own size. */
	cv::Mat mask;
	cv::Rect support;
	const bool any = ae::draw_target_mask(targets, {enlarge, blur}, width, height, &mask,
					      &support);
	FUZZ_CHECK((support & cv::Rect(0, 0, width, height)) == support);
	double lo = 0.0, hi = 0.0;
	cv::minMaxLoc(mask, &lo, &hi);
	FUZZ_CHECK(lo >= 0.0 && hi <= 1.0 + 1e-6);
	FUZZ_CHECK(!any || hi > 0.0);
	const double inside = support.area() > 0 ? cv::sum(mask(support))[0] : 0.0;
	FUZZ_CHECK(std::fabs(cv::sum(mask)[0] - inside) <= 1e-3 * (1.0 + inside));
	return 0;
}
