/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "paper_cases_bench.h"

#include <algorithm>
#include <cmath>

#include "autoexposure/contrast_autofocus.h"
#include "autoexposure/sim/defocus_blur.h"
#include "autoexposure/sim/closed_loop.h"
#include "autoexposure/sim/scene_source.h"
#include "line_measure.h"

namespace autoexposure::bench {

namespace {

/* Keeps the camera where it started: Table I's first column. */
class FixedSettings : public Controller
{
public:
	const char *name() const override { return "fixed"; }
	void configure(const ExposureLimits &limits, const ExposureSettings &start) override
	{
		(void)limits;
		(void)start;
	}
	ControllerOutput process(const FrameContext &frame) override
	{
		(void)frame;
		ControllerOutput out;
		out.state = ControllerState::Locked;
		return out;
	}
};

double median(std::vector<double> v)
{
	if (v.empty())
		return std::nan("");
	std::sort(v.begin(), v.end());
	const std::size_t mid = v.size() / 2;
	return v.size() % 2 ? v[mid] : 0.5 * (v[mid - 1] + v[mid]);
}

} /* namespace */

const std::vector<PaperMethod> &paper_methods()
{
	static const std::vector<PaperMethod> methods = {
		PaperMethod::Fixed, PaperMethod::Mean, PaperMethod::MeanContrastAf,
		PaperMethod::Sweep, PaperMethod::ParticleFilter,
	};
	return methods;
}

const char *paper_method_name(PaperMethod method)
{
	switch (method) {
	case PaperMethod::Fixed:
		return "fixed";
	case PaperMethod::Mean:
		return "mean";
	case PaperMethod::MeanContrastAf:
		return "mean+contrast-af";
	case PaperMethod::Sweep:
		return "sweep";
	case PaperMethod::ParticleFilter:
		return "particle-filter";
	}
	return "?";
}

bool parse_paper_method(const std::string &name, PaperMethod *out)
{
	for (PaperMethod m : paper_methods())
		if (name == paper_method_name(m)) {
			*out = m;
			return true;
		}
	return false;
}

std::unique_ptr<Controller> make_paper_controller(PaperMethod method, std::string *error)
{
	switch (method) {
	case PaperMethod::Fixed:
		return std::make_unique<FixedSettings>();
	case PaperMethod::Mean:
		return create_controller(Algorithm::Mean, error);
	case PaperMethod::MeanContrastAf:
		return with_contrast_autofocus(create_controller(Algorithm::Mean, error));
	case PaperMethod::Sweep:
		return create_controller(Algorithm::Sweep, error);
	case PaperMethod::ParticleFilter:
		return create_controller(Algorithm::ParticleFilter, error);
	}
	return nullptr;
}

ExposureLimits PaperRunOptions::default_limits()
{
	ExposureLimits l;
	l.exposure_min_us = 1000.0;
	l.exposure_max_us = 128000.0;
	l.gain_min_db = 0.0;
	l.gain_max_db = 0.0;
	l.focus_min = 0.0;
	l.focus_max = sim::kFocusMax; /* hdrsimsrc's range: 14 levels 0.1 D apart */
	return l;
}

ExposureSettings PaperRunOptions::default_start()
{
	ExposureSettings s;
	s.exposure_us = std::sqrt(1000.0 * 128000.0);
	s.gain_db = 0.0;
	s.focus = 0.5;
	return s;
}

namespace {

double reconverge_frames(const std::vector<sim::LoopFrame> &frames, const PaperRunOptions &o)
{
	std::size_t fall = 0;
	while (fall < frames.size() &&
	       frames[fall].scene_frame < static_cast<std::uint64_t>(o.light_fall_frame))
		fall++;
	double before = 0.0;
	for (std::size_t i = 0; i < fall; i++)
		if (!frames[i].output.probe)
			before = exposure_value_us(frames[i].taken_with);
	ExposureSettings top;
	top.exposure_us = o.limits.exposure_max_us;
	top.gain_db = o.limits.gain_max_db;
	const double wanted = std::min(before / std::sqrt(PaperRunOptions::kLightFallFactor),
				       exposure_value_us(top));
	for (std::size_t i = fall; i < frames.size(); i++)
		if (!frames[i].output.probe &&
		    exposure_value_us(frames[i].taken_with) >= wanted * (1.0 - 1e-9))
			return static_cast<double>(i - fall);
	return -1.0;
}

} /* namespace */

bool run_paper_case(const sim::PaperCase &c, PaperMethod method, const PaperRunOptions &options,
		    PaperRunResult *result, std::string *error)
{
	std::shared_ptr<const sim::SceneSource> scene = sim::SceneSource::open(c.scene, error);
	if (!scene)
		return false;
	sim::SimulatedCamera camera(scene, options.width, options.height, options.seed);
	sim::PaperCase scripted = c;
	if (options.light_fall_frame >= 0)
		scripted.illumination += ";step,frame=" + std::to_string(options.light_fall_frame) +
					 ",factor=" + std::to_string(PaperRunOptions::kLightFallFactor);
	if (!sim::apply_paper_case(scripted, &camera.renderer(), error))
		return false;
	std::unique_ptr<Controller> controller = make_paper_controller(method, error);
	if (!controller)
		return false;
	controller->set_probe_budget(options.probe_budget);

	LineMeasure lines([&camera] {
		std::vector<PolarLine> truth;
		for (const sim::LineSegment &s : camera.renderer().ground_truth_lines(camera.shown_frame()))
			truth.push_back(polar_line_of_segment(s.x0_px, s.y0_px, s.x1_px, s.y1_px));
		return truth;
	});
	lines.begin_run({options.frames, false});

	sim::LoopOptions loop;
	loop.control_delay = options.control_delay;
	loop.frames = options.frames;
	loop.scene_clock = sim::SceneClock::OutputFrames;
	loop.limits = options.limits;
	const std::vector<sim::LoopFrame> frames = sim::run_closed_loop(
		camera, *controller, options.start, loop,
		[&](const FrameContext &f, const ControllerOutput &out) { lines.observe(f, out); });

	const std::vector<sim::Decision> decisions = sim::split_decisions(frames);
	std::vector<double> probes, cpu_ms;
	for (const sim::Decision &d : decisions) {
		probes.push_back(d.probe_frames);
		cpu_ms.push_back(d.cpu_us / 1000.0);
	}
	auto mean = [](const std::vector<double> &v) {
		double sum = 0.0;
		for (double x : v)
			sum += x;
		return v.empty() ? std::nan("") : sum / v.size();
	};

	PaperRunResult &r = *result;
	r = {};
	r.case_name = c.name;
	r.method = method;
	r.frames = static_cast<int>(frames.size());
	r.output_frames = lines.measured_frames();
	r.decisions = static_cast<int>(decisions.size());
	r.lines_detected_mean = lines.mean_detected();
	r.lines_correct_mean = lines.mean_correct();
	r.frames_per_decision = decisions.empty() ? std::nan("")
						  : static_cast<double>(frames.size()) / decisions.size();
	r.probe_frames_per_decision = mean(probes);
	r.probe_frames_per_decision_median = median(probes);
	r.cpu_ms_per_decision = mean(cpu_ms);
	r.cpu_ms_per_decision_median = median(cpu_ms);
	r.line_measure_ms_median = median(lines.cpu_us()) / 1000.0;
	r.probe_budget = options.probe_budget;
	/* After the first contiguous run of probes (the first full scan): split_decisions
	 * cuts a decision at every probe run, which spread probes make many. */
	std::size_t scan = 0;
	while (scan < frames.size() && !frames[scan].output.probe)
		scan++;
	while (scan < frames.size() && frames[scan].output.probe)
		scan++;
	std::size_t probes_all = 0, probes_after = 0;
	for (std::size_t i = 0; i < frames.size(); i++) {
		probes_all += frames[i].output.probe;
		probes_after += i >= scan && frames[i].output.probe;
	}
	r.probe_share = frames.empty() ? 0.0 : static_cast<double>(probes_all) / frames.size();
	r.probe_share_after_scan = frames.size() > scan ? static_cast<double>(probes_after) /
								   (frames.size() - scan)
							: 0.0;
	for (auto f = frames.rbegin(); f != frames.rend(); ++f)
		if (!f->output.probe) {
			r.final_settings = f->taken_with;
			break;
		}
	if (options.light_fall_frame >= 0)
		r.reconverge_frames = reconverge_frames(frames, options);
	return true;
}

std::vector<Column> paper_result_columns()
{
	const auto one = printf_format("%.1f");
	const auto two = printf_format("%.2f");
	return {
		{"case", "case", {}},
		{"method", "method", {}},
		{"frames", "frames", printf_format("%.0f")},
		{"output_frames", "output frames", printf_format("%.0f")},
		{"decisions", "decisions", printf_format("%.0f")},
		{"lines_detected_mean", "N̄_det", one},
		{"lines_correct_mean", "N̄_cor", one},
		{"frames_per_decision", "frames / decision", one},
		{"probe_frames_per_decision", "probes / decision", one},
		{"probe_frames_per_decision_median", "probes / decision (median)", one},
		{"cpu_ms_per_decision", "CPU ms / decision", two},
		{"cpu_ms_per_decision_median", "CPU ms / decision (median)", two},
		{"line_measure_ms_median", "", {}},
		{"final_exposure_us", "", {}},
		{"final_focus", "", {}},
		{"probe_budget", "probe budget", printf_format("%.2f")},
		{"probe_share", "probe share", printf_format("%.3f")},
		{"probe_share_after_scan", "probe share after the first decision", printf_format("%.3f")},
		{"reconverge_frames", "frames to re-converge after the light falls", printf_format("%.0f")},
	};
}

void add_paper_result_row(ResultTable *table, const PaperRunResult &r)
{
	table->begin_row();
	table->set("case", r.case_name);
	table->set("method", paper_method_name(r.method));
	table->set("frames", r.frames);
	table->set("output_frames", r.output_frames);
	table->set("decisions", r.decisions);
	table->set("lines_detected_mean", r.lines_detected_mean);
	table->set("lines_correct_mean", r.lines_correct_mean);
	table->set("frames_per_decision", r.frames_per_decision);
	table->set("probe_frames_per_decision", r.probe_frames_per_decision);
	table->set("probe_frames_per_decision_median", r.probe_frames_per_decision_median);
	table->set("cpu_ms_per_decision", r.cpu_ms_per_decision);
	table->set("cpu_ms_per_decision_median", r.cpu_ms_per_decision_median);
	table->set("line_measure_ms_median", r.line_measure_ms_median);
	table->set("final_exposure_us", r.final_settings.exposure_us);
	table->set("final_focus", r.final_settings.focus);
	table->set("probe_budget", r.probe_budget);
	table->set("probe_share", r.probe_share);
	table->set("probe_share_after_scan", r.probe_share_after_scan);
	table->set("reconverge_frames", r.reconverge_frames);
}

void write_table_i(std::FILE *out, const std::vector<PaperRunResult> &results)
{
	std::vector<std::string> cases;
	std::vector<PaperMethod> methods;
	for (const PaperRunResult &r : results) {
		if (std::find(cases.begin(), cases.end(), r.case_name) == cases.end())
			cases.push_back(r.case_name);
		if (std::find(methods.begin(), methods.end(), r.method) == methods.end())
			methods.push_back(r.method);
	}
	auto find = [&](const std::string &c, PaperMethod m) -> const PaperRunResult * {
		for (const PaperRunResult &r : results)
			if (r.case_name == c && r.method == m)
				return &r;
		return nullptr;
	};
	auto cell = [](double v, const char *format) {
		char buf[32];
		if (std::isnan(v))
			return std::string();
		std::snprintf(buf, sizeof(buf), format, v);
		return std::string(buf);
	};
	auto header = [&](const char *first, const char *a, const char *b) {
		std::fprintf(out, "| %s |", first);
		for (PaperMethod m : methods)
			std::fprintf(out, " %s %s | %s %s |", paper_method_name(m), a,
				     paper_method_name(m), b);
		std::fprintf(out, "\n|---|");
		for (std::size_t i = 0; i < methods.size(); i++)
			std::fprintf(out, "---|---|");
		std::fprintf(out, "\n");
	};

	header("case", "N̄_det", "N̄_cor");
	for (const std::string &c : cases) {
		std::fprintf(out, "| %s |", c.c_str());
		for (PaperMethod m : methods) {
			const PaperRunResult *r = find(c, m);
			std::fprintf(out, " %s | %s |",
				     cell(r ? r->lines_detected_mean : std::nan(""), "%.1f").c_str(),
				     cell(r ? r->lines_correct_mean : std::nan(""), "%.1f").c_str());
		}
		std::fprintf(out, "\n");
	}

	std::fprintf(out, "\nProbe frames and process() CPU time per decision (mean; the "
		     "particle filter's first decision is its full scan):\n\n");
	header("case", "probes", "CPU ms");
	for (const std::string &c : cases) {
		std::fprintf(out, "| %s |", c.c_str());
		for (PaperMethod m : methods) {
			const PaperRunResult *r = find(c, m);
			std::fprintf(out, " %s | %s |",
				     cell(r ? r->probe_frames_per_decision : std::nan(""), "%.1f").c_str(),
				     cell(r ? r->cpu_ms_per_decision : std::nan(""), "%.2f").c_str());
		}
		std::fprintf(out, "\n");
	}
}

} /* namespace autoexposure::bench */
