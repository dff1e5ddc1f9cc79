/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "rig_bench.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <utility>

#include "autoexposure/exposure_loop.h"
#include "autoexposure/rig.h"
#include "autoexposure/sim/rig_oracle.h"
#include "autoexposure/sim/setting_latency.h"

namespace autoexposure::bench {

namespace {

constexpr double kFocus = 0.5; /* the scene sharp, as hdrsimsrc's */
constexpr int kCameras = 2;
const NormalizedRect kViews[kCameras] = {{0.0, 0.0, 0.5, 1.0}, {0.5, 0.0, 0.5, 1.0}};
const char *const kCameraNames[kCameras] = {"left half", "right half"};
const MeteringSpec kFullFrame{}; /* each camera's loop meters its whole frame */

/* One camera of the rig, run as the element runs it: its loop meters and
 * pairs (no controller of its own), the rig decides, the camera takes the
 * request control_delay frames later. */
struct Member {
	ExposureLoop loop;
	std::unique_ptr<Controller> controller; /* handed to the rig, as the element's */
	sim::SettingLatency camera;
	Rig::MemberId id = 0;
	ExposureSettings submitted;
	bool submitted_any = false;
};

} /* namespace */

bool run_rig(const std::shared_ptr<const sim::SceneSource> &scene, const std::string &label,
	     Algorithm algorithm, const RigRunOptions &o, RigRunResult *result, std::string *error)
{
	if (!create_controller(algorithm, error))
		return false;
	ExposureLimits limits;
	limits.exposure_max_us = 1e6 / o.fps;
	limits.gain_max_db = o.gain_max_db;
	sim::RigOracle views(scene, {std::begin(kViews), std::end(kViews)}, o.width, o.height, o.seed,
			     algorithm, limits, o.noise_frames, kFocus);
	ExposureSettings start;
	start.exposure_us = o.start_exposure_us;
	start.gain_db = 0.0;
	start.focus = kFocus;

	Rig rig(label);
	sim::LatencyModel latency;
	latency.delay_frames = o.control_delay;
	Member members[kCameras];
	for (Member &m : members) {
		m.controller = create_controller(algorithm, nullptr);
		m.loop.set_limits(views.limits());
		m.loop.start(start, true);
		m.camera.set_model(latency);
		m.camera.reset(start);
		m.id = rig.join(0.0, m.controller.get());
	}

	RigRunResult r;
	r.scene = label;
	r.algorithm = algorithm;
	r.frames = o.frames;
	const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / o.fps));
	std::vector<ExposureSettings> taken(static_cast<std::size_t>(o.frames));
	/* Frames the rig's controller took as probes: not judged. */
	std::vector<bool> probe(static_cast<std::size_t>(o.frames), false);
	for (int n = 0; n < o.frames; n++) {
		const auto index = static_cast<std::uint64_t>(n);
		ExposureSettings truth[kCameras];
		for (int c = 0; c < kCameras; c++) {
			Member &m = members[c];
			truth[c] = m.camera.in_effect(index);
			LoopInput in;
			in.image = &views.camera(c).take(index, truth[c]);
			in.metering = &kFullFrame;
			in.reported = &truth[c]; /* hdrsimsrc's settings meta */
			const LoopStep step = m.loop.process(in);
			RigFrame f;
			f.frame = step.frame;
			f.timestamp_ns = n * period_ns;
			f.period_ns = period_ns;
			f.image = in.image;
			f.reported = in.reported;
			f.limits = m.loop.limits();
			f.current = m.submitted_any ? m.submitted : step.taken_with;
			f.ready = m.loop.started();
			const RigDecision d = rig.submit(m.id, f);
			if (!d.warning.empty())
				r.warnings += (r.warnings.empty() ? "" : " ") + d.warning;
			r.members = d.members;
			/* The last camera's frame completes the instant: the answer
			 * carries the rig controller's output on it. (The element
			 * marks the frame after instead, see docs/elements.md.) */
			if (c == kCameras - 1)
				probe[static_cast<std::size_t>(n)] = d.output.probe;
			if (d.id > 0 && (!m.submitted_any || d.request != m.submitted)) {
				m.camera.write(index, d.request);
				m.submitted = d.request;
				m.submitted_any = true;
			}
		}
		if (truth[0] != truth[1])
			r.frames_apart++;
		taken[static_cast<std::size_t>(n)] = truth[0];
	}

	double joint_best = 0.0;
	const double joint_ev = views.oracle(-1, o.sweep_steps, &joint_best);
	/* Converged from the first frame the joint metric stays near its oracle
	 * on every frame that is not a probe; the worst from converge_within on. */
	double worst_after = 1e300;
	int last_output = -1; /* the last frame that is not a probe */
	bool stayed = true;
	for (int n = o.frames - 1; n >= 0; n--) {
		const auto i = static_cast<std::size_t>(n);
		if (probe[i]) {
			r.probe_frames++;
			continue;
		}
		if (last_output < 0)
			last_output = n;
		const double ratio = views.ratio(views.metric(taken[i], -1), joint_best);
		if (n >= o.converge_within)
			worst_after = std::min(worst_after, ratio);
		stayed = stayed && ratio >= o.min_ratio;
		if (stayed)
			r.converged_frame = n;
	}
	r.meets_criterion = r.frames_apart == 0 && r.converged_frame >= 0 &&
			    r.converged_frame <= o.converge_within;
	const ExposureSettings final_settings =
		taken[static_cast<std::size_t>(last_output >= 0 ? last_output : o.frames - 1)];
	r.final_ev_us = exposure_value_us(final_settings);
	for (int c = 0; c < kCameras; c++) {
		RigCameraResult cam;
		cam.camera = kCameraNames[c];
		cam.alone_ev_us = views.oracle(c, o.sweep_steps, &cam.alone_metric);
		cam.rig_metric = views.metric(final_settings, c);
		cam.ratio = views.ratio(cam.rig_metric, cam.alone_metric);
		r.cameras.push_back(cam);
	}
	RigCameraResult joint;
	joint.camera = "both (joint)";
	joint.alone_ev_us = joint_ev;
	joint.alone_metric = joint_best;
	joint.rig_metric = views.metric(final_settings, -1);
	/* NaN: no frame from converge_within on that is not a probe. */
	joint.ratio = worst_after <= 1e299 ? worst_after : std::nan("");
	r.cameras.push_back(joint);
	*result = std::move(r);
	return true;
}

std::vector<Column> rig_result_columns()
{
	const auto whole = printf_format("%.0f");
	const auto four = printf_format("%.4g");
	auto frame_or_never = [](double v) {
		return v < 0 ? std::string("never") : printf_format("%.0f")(v);
	};
	return {
		{"scene", "scene", {}},
		{"algorithm", "algorithm", {}},
		{"camera", "camera", {}},
		{"alone_best_ev_us", "alone: best EV (µs)", whole},
		{"alone_metric", "alone: metric", four},
		{"rig_ev_us", "rig: EV (µs)", whole},
		{"rig_metric", "rig: metric", four},
		{"rig_over_alone", "rig / alone", printf_format("%.2f")},
		{"converged_frame", "frames to converge", frame_or_never},
		{"frames_apart", "frames apart", whole},
		{"probe_frames", "probe frames", whole},
		{"meets_criterion", "", {}},
		{"frames", "", {}},
		{"members", "", {}},
	};
}

void add_rig_result_rows(ResultTable *table, const RigRunResult &r)
{
	for (const RigCameraResult &c : r.cameras) {
		table->begin_row();
		table->set("scene", r.scene);
		table->set("algorithm", algorithm_name(r.algorithm));
		table->set("camera", c.camera);
		table->set("alone_best_ev_us", c.alone_ev_us);
		table->set("alone_metric", c.alone_metric);
		table->set("rig_ev_us", r.final_ev_us);
		table->set("rig_metric", c.rig_metric);
		table->set("rig_over_alone", c.ratio);
		table->set("converged_frame", r.converged_frame);
		table->set("frames_apart", r.frames_apart);
		table->set("meets_criterion", r.meets_criterion ? 1.0 : 0.0);
		table->set("probe_frames", r.probe_frames);
		table->set("frames", r.frames);
		table->set("members", r.members);
	}
}

} /* namespace autoexposure::bench */
