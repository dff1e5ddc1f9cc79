/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/closed_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>

#include "autoexposure/sim/setting_latency.h"
#include "autoexposure/mean_controller.h"

namespace autoexposure::sim {

namespace {

constexpr double kFrameRate = 30.0;
constexpr double kFocus = 0.5;

const MeteringSpec &full_frame()
{
	static const MeteringSpec spec{};
	return spec;
}

} /* namespace */

double thread_cpu_us()
{
	timespec ts{};
	clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
	return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}

SimulatedCamera::SimulatedCamera(std::shared_ptr<const SceneSource> scene, int width, int height,
				 std::uint32_t seed)
	: renderer_(std::move(scene)), width_(width), height_(height)
{
	renderer_.set_format({OutputFormat::Gray8, width, height});
	renderer_.set_seed(seed);
	pixels_.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
}

const ImageView &SimulatedCamera::take(std::uint64_t index, const ExposureSettings &settings)
{
	FrameRequest req;
	req.index = index;
	req.time_s = index / kFrameRate;
	req.settings = settings;
	renderer_.render(req, pixels_.data(), width_);
	view_ = ImageView::gray8(pixels_.data(), width_, height_, width_);
	shown_frame_ = index;
	return view_;
}

double MetricGoal::score(double metric) const
{
	return kind == Kind::Maximum ? metric : -std::fabs(metric - target);
}

MetricGoal metric_goal(const Controller &controller)
{
	MetricGoal goal;
	if (const auto *mean = dynamic_cast<const MeanController *>(&controller)) {
		goal.kind = MetricGoal::Kind::Target;
		goal.target = mean->target();
	}
	return goal;
}

double controller_metric(Algorithm algorithm, const ExposureLimits &limits,
			 const ImageView &image, const ExposureSettings &taken_with,
			 const MeteringSpec *metering)
{
	std::unique_ptr<Controller> ctrl = create_controller(algorithm, nullptr);
	if (!ctrl)
		return 0.0;
	ctrl->configure(limits, taken_with);
	const MeteringSpec &spec = metering ? *metering : full_frame();
	FrameContext ctx;
	ctx.image = &image;
	ctx.taken_with = taken_with;
	ctx.metering = &spec;
	ctx.meter = meter(image, spec);
	return ctrl->process(ctx).metric;
}

double mean_metric(SimulatedCamera &camera, Algorithm algorithm, const ExposureLimits &limits,
		   const ExposureSettings &settings, std::uint64_t first_frame, int frames)
{
	const int n = std::max(frames, 1);
	double sum = 0.0;
	for (int k = 0; k < n; k++)
		sum += controller_metric(algorithm, limits,
					 camera.take(first_frame + static_cast<std::uint64_t>(k), settings),
					 settings);
	return sum / n;
}

Oracle find_oracle(SimulatedCamera &camera, Algorithm algorithm, const ExposureLimits &limits,
		   const OracleSweep &sweep, std::uint64_t frame, std::vector<Oracle> *probes)
{
	std::unique_ptr<Controller> probe_ctrl = create_controller(algorithm, nullptr);
	if (!probe_ctrl)
		return {};
	const MetricGoal goal = metric_goal(*probe_ctrl);

	Oracle best;
	bool have_best = false;
	auto probe = [&](double us, double gain_db) {
		ExposureSettings s;
		s.exposure_us = us;
		s.gain_db = gain_db;
		s.focus = kFocus;
		const double m = mean_metric(camera, algorithm, limits, s, frame, sweep.noise_frames);
		if (probes)
			probes->push_back({s, m});
		/* Strictly better only: ties keep the earlier (lower gain, shorter) setting. */
		if (!have_best || goal.score(m) > goal.score(best.metric)) {
			best = {s, m};
			have_best = true;
		}
	};
	const std::vector<ExposureSettings> captured =
		camera.renderer().scene().captured_settings(frame);
	if (!captured.empty()) {
		for (const ExposureSettings &s : captured)
			probe(s.exposure_us, s.gain_db);
		return best;
	}
	const double step = std::log(sweep.max_us / sweep.min_us) / (sweep.steps - 1);
	for (double gain_db : sweep.gains_db)
		for (int i = 0; i < sweep.steps; i++)
			probe(sweep.min_us * std::exp(step * i), gain_db);
	const ExposureSettings centre = best.settings;
	for (int i = -sweep.refine_steps / 2; i <= sweep.refine_steps / 2; i++)
		probe(centre.exposure_us * std::exp(step * 2.0 * i / sweep.refine_steps),
		      centre.gain_db);
	return best;
}

std::vector<LoopFrame> run_closed_loop(SimulatedCamera &camera, Controller &controller,
				       const ExposureSettings &start, const LoopOptions &options,
				       const FrameObserver &observe)
{
	ExposureLoop loop(options.loop_delay);
	loop.set_controller(&controller);
	loop.set_limits(options.limits);
	/* The camera is at the start; what the controller is told is clamped. */
	loop.start(start, true);
	LatencyModel model;
	model.delay_frames = options.control_delay;
	model.jitter = options.delay_jitter;
	model.write_drop = options.write_drop;
	model.seed = options.latency_seed;
	SettingLatency pipeline(model);
	pipeline.reset(start);
	const bool per_output = options.scene_clock == SceneClock::OutputFrames;
	const long max_frames = !per_output         ? options.frames
				: options.max_frames > 0 ? options.max_frames
							 : 1000L * options.frames;
	std::vector<LoopFrame> frames;
	frames.reserve(static_cast<std::size_t>(std::max(options.frames, 0)));
	std::uint64_t scene_frame = 0;
	for (long n = 0; n < max_frames && scene_frame < static_cast<std::uint64_t>(options.frames);
	     n++) {
		const auto index = static_cast<std::uint64_t>(n);
		if (!per_output)
			scene_frame = index;
		const ExposureSettings truth = pipeline.in_effect(index);
		LoopInput in;
		in.image = &camera.take(scene_frame, truth);
		in.metering = &full_frame();
		in.reported = options.report_settings ? &truth : nullptr;
		in.targets = options.targets;

		const double cpu0 = thread_cpu_us();
		const auto t0 = std::chrono::steady_clock::now();
		LoopStep step = loop.process(in);
		const auto t1 = std::chrono::steady_clock::now();
		const double cpu1 = thread_cpu_us();

		LoopFrame f;
		f.scene_frame = scene_frame;
		f.taken_with = truth;
		f.paired_with = step.taken_with;
		f.output = step.output;
		f.judged = step.ran;
		f.control_delay = step.control_delay;
		f.delay_source = step.delay_source;
		f.mean = step.meter.mean;
		f.process_us = std::chrono::duration<double, std::micro>(t1 - t0).count();
		f.process_cpu_us = cpu1 - cpu0;
		f.warning = std::move(step.warning);
		if (observe) {
			FrameContext ctx;
			ctx.frame = index;
			ctx.image = in.image;
			ctx.taken_with = truth;
			ctx.metering = in.metering;
			ctx.meter = step.meter;
			ctx.targets = options.targets;
			observe(ctx, step.output);
		}
		if (step.output.has_request)
			pipeline.write(index, step.output.request, step.rewrite);
		if (per_output && !step.output.probe)
			scene_frame++;
		frames.push_back(std::move(f));
	}
	return frames;
}

std::vector<Decision> split_decisions(const std::vector<LoopFrame> &frames)
{
	const bool probes = std::any_of(frames.begin(), frames.end(),
					[](const LoopFrame &f) { return f.output.probe; });
	std::vector<Decision> decisions;
	bool had_round = false;
	for (std::size_t n = 0; n < frames.size(); n++) {
		const bool probe = frames[n].output.probe;
		/* A new decision: every frame without probes, else where a round begins,
		 * the frames before the first round belonging to it. */
		const bool round_starts = probe && (n == 0 || !frames[n - 1].output.probe);
		const bool starts = !probes || n == 0 || (round_starts && had_round);
		had_round = had_round || probe;
		if (starts)
			decisions.push_back({static_cast<int>(n), 0, 0, 0.0});
		Decision &d = decisions.back();
		d.frames++;
		d.probe_frames += probe ? 1 : 0;
		d.cpu_us += frames[n].process_cpu_us;
	}
	return decisions;
}

ConvergenceCriterion ConvergenceCriterion::for_goal(const MetricGoal &goal, double tolerance)
{
	ConvergenceCriterion c;
	c.min_ratio = 1.0 - tolerance;
	if (goal.kind == MetricGoal::Kind::Target)
		c.max_ratio = 1.0 + tolerance;
	return c;
}

Convergence measure_convergence(const std::vector<LoopFrame> &frames, double oracle_metric,
				const ConvergenceCriterion &criterion)
{
	Convergence r;
	const int count = static_cast<int>(frames.size());
	if (count == 0)
		return r;
	auto in_band = [&](double m) {
		return m >= criterion.min_ratio * oracle_metric &&
		       (std::isinf(criterion.max_ratio) || m <= criterion.max_ratio * oracle_metric);
	};
	for (int n = count - 1; n >= 0 && in_band(frames[n].output.metric); n--)
		r.converged = n;

	const int window = std::clamp(criterion.final_frames, 1, count);
	double log_settled = 0.0;
	for (int n = count - window; n < count; n++) {
		r.final_ratio += frames[n].output.metric / oracle_metric / window;
		log_settled += std::log(exposure_value_us(frames[n].taken_with)) / window;
	}

	if (r.converged >= 0) {
		double m_lo = frames[r.converged].output.metric, m_hi = m_lo;
		double e_lo = exposure_value_us(frames[r.converged].taken_with), e_hi = e_lo;
		for (int n = r.converged; n < count; n++) {
			m_lo = std::min(m_lo, frames[n].output.metric);
			m_hi = std::max(m_hi, frames[n].output.metric);
			e_lo = std::min(e_lo, exposure_value_us(frames[n].taken_with));
			e_hi = std::max(e_hi, exposure_value_us(frames[n].taken_with));
		}
		r.oscillation = (m_hi - m_lo) / oracle_metric;
		r.exposure_spread = e_hi / e_lo;
	}

	/* Beyond the settled value on the far side of the start. */
	const double log_start = std::log(exposure_value_us(frames.front().taken_with));
	const double direction = log_settled >= log_start ? 1.0 : -1.0;
	double past = 0.0;
	for (const LoopFrame &f : frames)
		past = std::max(past, direction * (std::log(exposure_value_us(f.taken_with)) -
						   log_settled));
	r.overshoot_ev = past / std::log(2.0);
	return r;
}

} /* namespace autoexposure::sim */
