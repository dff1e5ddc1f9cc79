/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "task_measures.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <map>
#include <memory>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "autoexposure/sim/motion_path.h"
#include "autoexposure/sim/scene_source.h"
#include "autoexposure/sim/target_script.h"
#include "autoexposure/tags/apriltag_pattern.h"
#include "detection_measure.h"
#include "feature_counts.h"
#include "feature_tracking.h"

namespace autoexposure::bench {

namespace {

/* The FAST: stricter than FeatureCounter's 10, so that sensor noise
 * alone makes few corners. */
constexpr int kFastThreshold = 20;
constexpr double kTolerance = 0.05; /* ae-bench's convergence band */
/*
 * The smallest minimum eigenvalue of a Shi-Tomasi corner that counts, in
 * OpenCV's units (3×3 Sobel and 3×3 block on 8-bit levels / 255): about an
 * ideal corner of 20 levels' contrast, FAST's threshold.
 */
constexpr double kShiTomasiMinEigen = 1e-3;

cv::Mat gray_of(const ImageView &image)
{
	return cv::Mat(image.height, image.width, CV_8UC1, const_cast<std::uint8_t *>(image.data),
		       static_cast<std::size_t>(image.stride_bytes));
}

/* The best value of one measure in a sweep and where it was. */
struct Best {
	double value = -1.0;
	ExposureSettings settings;

	void offer(double v, const ExposureSettings &s)
	{
		/* Strictly better: ties keep the earlier (lower gain, shorter) setting. */
		if (v > value) {
			value = v;
			settings = s;
		}
	}
};

/* The corners of a frame: FAST at the threshold, Shi-Tomasi as FeatureCounter. */
class CornerScorer
{
public:
	CornerScorer()
		: fast_(cv::FastFeatureDetector::create(kFastThreshold, true,
							cv::FastFeatureDetector::TYPE_9_16))
	{
	}

	double fast(const cv::Mat &gray) const
	{
		std::vector<cv::KeyPoint> keypoints;
		fast_->detect(gray, keypoints);
		return static_cast<double>(keypoints.size());
	}

	/* FeatureCounter's corners whose score is at least kShiTomasiMinEigen:
	 * its quality level is relative to the frame's strongest corner, so a
	 * nearly black frame's noise would count as many corners as a good one. */
	double shi_tomasi(const cv::Mat &gray)
	{
		std::vector<cv::Point2f> corners;
		cv::goodFeaturesToTrack(gray, corners, 0, FeatureCounter::kShiTomasiQuality,
					FeatureCounter::kShiTomasiMinDistancePx, cv::noArray(),
					FeatureCounter::kShiTomasiBlockSize, false);
		cv::cornerMinEigenVal(gray, eigen_, FeatureCounter::kShiTomasiBlockSize, 3);
		int strong = 0;
		for (const cv::Point2f &c : corners)
			strong += eigen_.at<float>(cvRound(c.y), cvRound(c.x)) >= kShiTomasiMinEigen;
		return static_cast<double>(strong);
	}

private:
	cv::Ptr<cv::FastFeatureDetector> fast_;
	cv::Mat eigen_;
};

/* What one scene's sweeps found best, per measure. */
struct SceneBest {
	Best fast, shi_tomasi, tag, klt;
};

std::vector<double> sweep_shutters_us(const sim::OracleSweep &sweep)
{
	std::vector<double> us;
	const double step = std::log(sweep.max_us / sweep.min_us) / (sweep.steps - 1);
	for (int i = 0; i < sweep.steps; i++)
		us.push_back(sweep.min_us * std::exp(step * i));
	return us;
}

/* The coarse grid, then for each measure (by @p probe's index) a finer look
 * around its best at its gain, ±one coarse step, as find_oracle() does. */
template <typename Probe>
void sweep_grid(const sim::OracleSweep &sweep, std::vector<Best *> bests, const Probe &probe)
{
	ExposureSettings s;
	s.focus = 0.5;
	for (double gain_db : sweep.gains_db)
		for (double us : sweep_shutters_us(sweep)) {
			s.exposure_us = us;
			s.gain_db = gain_db;
			probe(s, -1);
		}
	const double step = std::log(sweep.max_us / sweep.min_us) / (sweep.steps - 1);
	for (std::size_t m = 0; m < bests.size(); m++) {
		const ExposureSettings centre = bests[m]->settings;
		for (int i = -sweep.refine_steps / 2; i <= sweep.refine_steps / 2; i++) {
			s = centre;
			s.exposure_us = centre.exposure_us * std::exp(step * 2.0 * i / sweep.refine_steps);
			probe(s, static_cast<int>(m));
		}
	}
}

struct TaskScenario {
	std::shared_ptr<const sim::SceneSource> source;
	sim::TargetScript target;
	sim::TargetPattern pattern;
	sim::MotionPath pan;
};

ExposureLimits bench_limits(const TaskOptions &o)
{
	/* A camera's range, the sweeps' own: the best of every measure is one the
	 * controllers can reach, and the methods that scan their range (sweep,
	 * particle-filter) scan a real one, not ae-bench's 0.1 µs..1000 s. */
	ExposureLimits limits;
	limits.exposure_min_us = o.sweep.min_us;
	limits.exposure_max_us = o.sweep.max_us;
	limits.gain_min_db = 0.0;
	limits.gain_max_db = *std::max_element(o.sweep.gains_db.begin(), o.sweep.gains_db.end());
	return limits;
}

/* One scene's runs on three cameras: still (own metric, corners), still with
 * the tag (detections) and panned (KLT), the tag only where it is measured. */
class SceneRuns
{
public:
	SceneRuns(const TaskOptions &o, const TaskScenario &s, DetectionMeasure *detection)
		: o_(o), still_(s.source, o.width, o.height, o.seed),
		  tagged_(s.source, o.width, o.height, o.seed),
		  pan_(s.source, o.width, o.height, o.seed), detection_(detection),
		  limits_(bench_limits(o))
	{
		tagged_.renderer().set_target(s.target, s.pattern);
		pan_.renderer().set_motion(s.pan);
	}

	/* Each measure's sweep, on the view and noise of the runs' last frames. */
	SceneBest sweep()
	{
		SceneBest best;
		const std::uint64_t last = static_cast<std::uint64_t>(o_.frames - 1);
		sweep_grid(o_.sweep, {&best.fast, &best.shi_tomasi}, [&](const ExposureSettings &s, int m) {
			const ImageView &image = still_.take(last, s);
			const cv::Mat gray = gray_of(image);
			if (m < 0 || m == 0)
				best.fast.offer(scorer_.fast(gray), s);
			if (m < 0 || m == 1)
				best.shi_tomasi.offer(scorer_.shi_tomasi(gray), s);
		});
		sweep_grid(o_.sweep, {}, [&](const ExposureSettings &s, int) {
			best.tag.offer(tag_found(tagged_.take(last, s), last) ? 1.0 : 0.0, s);
		});
		sweep_grid(o_.sweep, {&best.klt}, [&](const ExposureSettings &s, int) {
			cv::Mat earlier;
			gray_of(pan_.take(last - 1, s)).copyTo(earlier);
			best.klt.offer(FeatureTracker::track(earlier, gray_of(pan_.take(last, s))).inliers,
				       s);
		});
		return best;
	}

	struct Still {
		double own_ratio = 0.0, fast = 0.0, shi_tomasi = 0.0, tag = 0.0;
		ExposureSettings final_settings;
		int converged = -1;
	};
	struct Pan {
		double klt = 0.0;
		ExposureSettings final_settings;
	};

	enum class View { Still, Tagged, Pan };

	sim::Oracle oracle(Algorithm a, View v)
	{
		return sim::find_oracle(camera(v), a, limits_, o_.sweep, 0);
	}

	/*
	 * Still or tagged: the corners (still) or detections (tagged) of the
	 * final frames, and the own metric against @p oracle. The final frames
	 * are the last final_frames that are not probes (a consumer skips
	 * those) in the run's second half; a run with none there scores 0.
	 */
	Still run_still(Algorithm a, View v, const ExposureSettings &start, const sim::Oracle &oracle)
	{
		Still r;
		const bool tagged = v == View::Tagged;
		std::vector<std::array<double, 3>> scores; /* fast, shi_tomasi, tag per frame kept */
		detection_->begin_run({o_.frames, false});
		const std::vector<sim::LoopFrame> frames =
			run(a, start, camera(v), tagged ? detection_->targets() : nullptr,
			    [&](const FrameContext &f, const ControllerOutput &out) {
				    if (tagged) /* every frame: its boxes go back */
					    detection_->observe(f, out);
				    if (!in_window(f, out))
					    return;
				    const cv::Mat gray = gray_of(*f.image);
				    if (tagged)
					    scores.push_back({0.0, 0.0, detection_->targets()->empty() ? 0.0 : 1.0});
				    else
					    scores.push_back({scorer_.fast(gray), scorer_.shi_tomasi(gray), 0.0});
			    });
		const std::array<double, 3> mean = mean_of_last(scores);
		r.fast = mean[0];
		r.shi_tomasi = mean[1];
		r.tag = mean[2];
		std::unique_ptr<Controller> ctrl = create_controller(a, nullptr);
		const sim::ConvergenceCriterion criterion =
			sim::ConvergenceCriterion::for_goal(sim::metric_goal(*ctrl), kTolerance);
		const sim::Convergence c = sim::measure_convergence(frames, oracle.metric, criterion);
		r.own_ratio = c.final_ratio;
		r.converged = c.converged;
		r.final_settings = last_kept(frames);
		return r;
	}

	/* KLT inliers between consecutive frames kept (as run_still's), the last
	 * final_frames pairs. */
	Pan run_pan(Algorithm a, const ExposureSettings &start)
	{
		Pan r;
		cv::Mat previous;
		std::vector<std::array<double, 3>> inliers;
		const std::vector<sim::LoopFrame> frames =
			run(a, start, pan_, nullptr, [&](const FrameContext &f, const ControllerOutput &out) {
				if (!in_window(f, out))
					return;
				const cv::Mat gray = gray_of(*f.image);
				if (!previous.empty())
					inliers.push_back(
						{static_cast<double>(FeatureTracker::track(previous, gray).inliers),
						 0.0, 0.0});
				gray.copyTo(previous);
			});
		r.klt = mean_of_last(inliers)[0];
		r.final_settings = last_kept(frames);
		return r;
	}

private:
	bool in_window(const FrameContext &f, const ControllerOutput &out) const
	{
		return !out.probe && static_cast<int>(f.frame) >= o_.frames / 2;
	}

	std::array<double, 3> mean_of_last(const std::vector<std::array<double, 3>> &v) const
	{
		std::array<double, 3> mean{0.0, 0.0, 0.0};
		const std::size_t n = std::min<std::size_t>(v.size(), o_.final_frames);
		for (std::size_t i = v.size() - n; i < v.size(); i++)
			for (int k = 0; k < 3; k++)
				mean[k] += v[i][k] / n;
		return mean;
	}

	/* The settings of the last frame that is not a probe (the last frame when all are). */
	static ExposureSettings last_kept(const std::vector<sim::LoopFrame> &frames)
	{
		for (auto f = frames.rbegin(); f != frames.rend(); ++f)
			if (!f->output.probe)
				return f->taken_with;
		return frames.back().taken_with;
	}

	sim::SimulatedCamera &camera(View v)
	{
		return v == View::Still ? still_ : v == View::Tagged ? tagged_ : pan_;
	}

	bool tag_found(const ImageView &image, std::uint64_t frame)
	{
		FrameContext f;
		f.frame = frame;
		f.image = &image;
		detection_->observe(f, ControllerOutput());
		return !detection_->targets()->empty();
	}

	std::vector<sim::LoopFrame> run(Algorithm a, const ExposureSettings &start,
					sim::SimulatedCamera &camera, const TargetList *targets,
					const sim::FrameObserver &observe)
	{
		std::unique_ptr<Controller> ctrl = create_controller(a, nullptr);
		sim::LoopOptions loop;
		loop.control_delay = o_.control_delay;
		loop.frames = o_.frames;
		loop.limits = limits_;
		loop.targets = targets;
		return sim::run_closed_loop(camera, *ctrl, start, loop, observe);
	}

	const TaskOptions &o_;
	sim::SimulatedCamera still_;
	sim::SimulatedCamera tagged_;
	sim::SimulatedCamera pan_;
	CornerScorer scorer_;
	DetectionMeasure *detection_;
	ExposureLimits limits_;
};

std::string ratio_label(double r)
{
	char buf[32];
	std::snprintf(buf, sizeof(buf), r < 1.0 ? "1/%g×" : "%g×", r < 1.0 ? 1.0 / r : r);
	return buf;
}

double ratio_of(double value, const Best &best)
{
	return best.value > 0.0 ? value / best.value : std::nan("");
}

bool make_scenario(const TaskOptions &o, const TaskScene &scene, TaskScenario *s,
		   std::string *error)
{
	s->source = sim::SceneSource::open(scene.spec, error);
	if (!s->source) {
		*error = "cannot open scene '" + scene.spec + "': " + *error;
		return false;
	}
	if (!s->source->captured_settings(0).empty()) {
		*error = scene.spec + ": real images (nearest mode) have no tag and do not pan";
		return false;
	}
	const std::string target = scene.target.empty() ? kTaskTarget : scene.target;
	if (!sim::TargetScript::parse(target, &s->target, error) || !s->target.active() ||
	    !tags::apriltag_pattern(s->target.family(), s->target.id(), &s->pattern, error)) {
		*error = "bad target '" + target + "': " + *error;
		return false;
	}
	if (!sim::MotionPath::parse(o.pan, &s->pan, error)) {
		*error = "bad pan '" + o.pan + "': " + *error;
		return false;
	}
	return true;
}

std::string lower(std::string s)
{
	for (char &c : s)
		c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
	return s;
}

std::string cell(double v)
{
	if (std::isnan(v))
		return "–";
	char buf[32];
	std::snprintf(buf, sizeof(buf), "%.2f", v);
	return buf;
}

} /* namespace */

/* A markdown header: @p lead's columns, then one per measure. */
static void measure_header(std::FILE *out, const std::vector<const char *> &lead)
{
	std::string rule = "|";
	for (const char *c : lead) {
		std::fprintf(out, "| %s ", c);
		rule += "---|";
	}
	for (TaskMeasure m : kTaskMeasures) {
		std::fprintf(out, "| %s ", task_measure_title(m));
		rule += "---|";
	}
	std::fprintf(out, "|\n%s\n", rule.c_str());
}

const char *task_ratio_key(TaskMeasure m)
{
	switch (m) {
	case TaskMeasure::Own: return "own_ratio";
	case TaskMeasure::Fast: return "fast_ratio";
	case TaskMeasure::ShiTomasi: return "shi_tomasi_ratio";
	case TaskMeasure::Klt: return "klt_ratio";
	case TaskMeasure::Tag: return "tag_ratio";
	}
	return "";
}

const char *task_measure_title(TaskMeasure m)
{
	switch (m) {
	case TaskMeasure::Own: return "own metric";
	case TaskMeasure::Fast: return "FAST";
	case TaskMeasure::ShiTomasi: return "Shi-Tomasi";
	case TaskMeasure::Klt: return "KLT inliers";
	case TaskMeasure::Tag: return "tag";
	}
	return "";
}

std::vector<Column> task_columns()
{
	std::vector<Column> c = {
		{"scene", "scene", {}},
		{"half", "half", {}},
		{"algorithm", "algorithm", {}},
		{"start_label", "start", {}},
		{"start_ratio", "", {}},
		{"converged_frame", "", {}},
		{"final_exposure_us", "", {}},
		{"final_gain_db", "", {}},
		{"pan_final_exposure_us", "", {}},
		{"pan_final_gain_db", "", {}},
	};
	for (const char *m : {"fast", "shi_tomasi", "tag", "klt"}) {
		const std::string k = m;
		c.push_back({k, "", {}});
		c.push_back({k + "_best", "", {}});
		c.push_back({k + "_best_exposure_us", "", {}});
		c.push_back({k + "_best_gain_db", "", {}});
	}
	for (TaskMeasure m : kTaskMeasures)
		c.push_back({task_ratio_key(m), task_measure_title(m), printf_format("%.2f")});
	return c;
}

char task_half(const std::vector<std::string> &labels, const std::string &label)
{
	std::vector<std::string> sorted;
	for (const std::string &l : labels)
		sorted.push_back(lower(l));
	std::sort(sorted.begin(), sorted.end());
	sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
	const auto at = std::find(sorted.begin(), sorted.end(), lower(label)) - sorted.begin();
	return at % 2 == 0 ? 'A' : 'B';
}

bool run_task_measures(const TaskOptions &o, const std::vector<TaskScene> &scenes,
		       ResultTable *table, std::string *error, std::FILE *log)
{
	/* Every scene opened first, so that a typo costs no benchmark time. */
	std::vector<TaskScenario> scenarios(scenes.size());
	std::vector<std::string> labels;
	for (std::size_t i = 0; i < scenes.size(); i++) {
		if (!make_scenario(o, scenes[i], &scenarios[i], error))
			return false;
		labels.push_back(scenes[i].label);
	}
	table->add_columns(task_columns());
	for (std::size_t i = 0; i < scenes.size(); i++) {
		const std::string &label = scenes[i].label;
		std::unique_ptr<DetectionMeasure> detection =
			DetectionMeasure::create(scenarios[i].target, scenarios[i].pattern, error);
		if (!detection)
			return false;
		SceneRuns runs(o, scenarios[i], detection.get());
		const SceneBest best = runs.sweep();
		if (log)
			std::fprintf(log,
				     "ae-bench: %s: best FAST %.0f, Shi-Tomasi %.0f, KLT inliers %.0f, "
				     "tag %s\n",
				     label.c_str(), best.fast.value, best.shi_tomasi.value,
				     best.klt.value, best.tag.value > 0 ? "found" : "never found");
		for (Algorithm a : o.algorithms) {
			/* Without a tag detection-focus is mean metering: its corners and
			 * tracks would repeat mean's, so it runs with the tag only, its own
			 * metric measured there. */
			using View = SceneRuns::View;
			const bool tag_only = a == Algorithm::DetectionFocus;
			const sim::Oracle tag_oracle = runs.oracle(a, View::Tagged);
			const sim::Oracle oracle = tag_only ? tag_oracle : runs.oracle(a, View::Still);
			const sim::Oracle pan_oracle = tag_only ? sim::Oracle() : runs.oracle(a, View::Pan);
			const bool pans = !tag_only;
			for (double ratio : o.start_ratios) {
				auto start_of = [&](const sim::Oracle &from) {
					ExposureSettings s = from.settings;
					s.exposure_us = ratio * exposure_value_us(from.settings);
					s.gain_db = 0.0;
					return s;
				};
				SceneRuns::Still still =
					runs.run_still(a, View::Tagged, start_of(tag_oracle), tag_oracle);
				const double tag = still.tag;
				if (!tag_only)
					still = runs.run_still(a, View::Still, start_of(oracle), oracle);
				still.tag = tag;
				SceneRuns::Pan pan;
				if (pans)
					pan = runs.run_pan(a, start_of(pan_oracle));

				table->begin_row();
				table->set("scene", label);
				table->set("half", std::string(1, task_half(labels, label)));
				table->set("algorithm", algorithm_name(a));
				table->set("start_label", ratio_label(ratio));
				table->set("start_ratio", ratio);
				table->set("converged_frame", still.converged);
				table->set("final_exposure_us", still.final_settings.exposure_us);
				table->set("final_gain_db", still.final_settings.gain_db);
				auto put = [&](const std::string &k, double v, const Best &b) {
					table->set(k, v);
					table->set(k + "_best", b.value);
					table->set(k + "_best_exposure_us", b.settings.exposure_us);
					table->set(k + "_best_gain_db", b.settings.gain_db);
				};
				put("tag", still.tag, best.tag);
				table->set("own_ratio", still.own_ratio);
				table->set("tag_ratio", ratio_of(still.tag, best.tag));
				if (!tag_only) {
					put("fast", still.fast, best.fast);
					put("shi_tomasi", still.shi_tomasi, best.shi_tomasi);
					table->set("fast_ratio", ratio_of(still.fast, best.fast));
					table->set("shi_tomasi_ratio",
						   ratio_of(still.shi_tomasi, best.shi_tomasi));
				}
				if (pans) {
					put("klt", pan.klt, best.klt);
					table->set("pan_final_exposure_us", pan.final_settings.exposure_us);
					table->set("pan_final_gain_db", pan.final_settings.gain_db);
					table->set("klt_ratio", ratio_of(pan.klt, best.klt));
				}
				if (log)
					std::fprintf(log,
						     "ae-bench: %s %s from %s: own %.2f, FAST %.2f, "
						     "Shi-Tomasi %.2f, KLT %.2f, tag %.2f of the best\n",
						     label.c_str(), algorithm_name(a),
						     ratio_label(ratio).c_str(), still.own_ratio,
						     tag_only ? std::nan("") : ratio_of(still.fast, best.fast),
						     tag_only ? std::nan("")
							      : ratio_of(still.shi_tomasi, best.shi_tomasi),
						     pans ? ratio_of(pan.klt, best.klt) : std::nan(""),
						     ratio_of(still.tag, best.tag));
			}
		}
	}
	return true;
}

TaskDistribution task_distribution(const ResultTable &table, const std::string &algorithm,
				   TaskMeasure m, char half)
{
	std::vector<std::pair<double, std::string>> v;
	for (std::size_t r = 0; r < table.rows(); r++) {
		const double x = table.number(r, task_ratio_key(m));
		if (table.text(r, "algorithm") != algorithm || std::isnan(x) ||
		    (half && table.text(r, "half") != std::string(1, half)))
			continue;
		v.emplace_back(x, table.text(r, "scene"));
	}
	TaskDistribution d;
	d.runs = static_cast<int>(v.size());
	if (v.empty()) {
		d.median = d.worst_tenth = d.worst = std::nan("");
		return d;
	}
	std::sort(v.begin(), v.end());
	const std::size_t n = v.size();
	d.median = n % 2 ? v[n / 2].first : 0.5 * (v[n / 2 - 1].first + v[n / 2].first);
	d.worst_tenth = v[static_cast<std::size_t>(std::ceil(0.1 * n)) - 1].first;
	d.worst = v.front().first;
	d.worst_scene = v.front().second;
	return d;
}

void write_task_markdown(std::FILE *out, const ResultTable &table, const TaskOptions &o)
{
	/* Scenes and algorithms in order of first appearance. */
	std::vector<std::string> scenes, algorithms;
	for (std::size_t r = 0; r < table.rows(); r++) {
		for (auto [list, key] : {std::pair{&scenes, "scene"}, std::pair{&algorithms, "algorithm"}})
			if (std::find(list->begin(), list->end(), table.text(r, key)) == list->end())
				list->push_back(table.text(r, key));
	}

	std::fprintf(out, "Task-level measures, %dx%d, %d frames, each measure over the last %d "
		     "frames that are not probes (KLT: frame pairs) in the second half of the "
		     "run, as a ratio to the best of its own sweep of the scene; the worse of "
		     "the start ratios:\n\n",
		     o.width, o.height, o.frames, o.final_frames);
	measure_header(out, {"scene", "half", "algorithm"});
	for (const std::string &s : scenes)
		for (const std::string &a : algorithms) {
			std::map<TaskMeasure, double> worst;
			std::string half;
			bool any = false;
			for (std::size_t r = 0; r < table.rows(); r++) {
				if (table.text(r, "scene") != s || table.text(r, "algorithm") != a)
					continue;
				any = true;
				half = table.text(r, "half");
				for (TaskMeasure m : kTaskMeasures) {
					const double x = table.number(r, task_ratio_key(m));
					if (!std::isnan(x) && (!worst.count(m) || x < worst[m]))
						worst[m] = x;
				}
			}
			if (!any)
				continue;
			std::fprintf(out, "| %s | %s | %s |", s.c_str(), half.c_str(), a.c_str());
			for (TaskMeasure m : kTaskMeasures)
				std::fprintf(out, " %s |", cell(worst.count(m) ? worst[m] : std::nan("")).c_str());
			std::fprintf(out, "\n");
		}

	std::fprintf(out, "\nThe best of each sweep (count, at µs / dB):\n\n"
		     "| scene | FAST | Shi-Tomasi | KLT inliers | tag found |\n|---|---|---|---|---|\n");
	for (const std::string &s : scenes)
		for (std::size_t r = 0; r < table.rows(); r++) {
			if (table.text(r, "scene") != s)
				continue;
			std::fprintf(out, "| %s |", s.c_str());
			for (const char *k : {"fast", "shi_tomasi", "klt"}) {
				const std::string key = k;
				std::fprintf(out, " %.0f at %.0f / %.0f |", table.number(r, key + "_best"),
					     table.number(r, key + "_best_exposure_us"),
					     table.number(r, key + "_best_gain_db"));
			}
			std::fprintf(out, " %s |\n", table.number(r, "tag_best") > 0 ? "yes" : "never");
			break;
		}

	for (char half : {'\0', 'A', 'B'}) {
		std::fprintf(out, "\nPer method over %s (runs: scene × start): median / worst 10 %% / "
			     "worst (its scene):\n\n",
			     half == 'A' ? "half A of the scenes"
			     : half == 'B' ? "half B of the scenes (held out)"
					   : "every scene");
		measure_header(out, {"algorithm"});
		for (const std::string &a : algorithms) {
			std::fprintf(out, "| %s |", a.c_str());
			for (TaskMeasure m : kTaskMeasures) {
				const TaskDistribution d = task_distribution(table, a, m, half);
				if (d.runs == 0)
					std::fprintf(out, " – |");
				else
					std::fprintf(out, " %s / %s / %s (%s) |", cell(d.median).c_str(),
						     cell(d.worst_tenth).c_str(), cell(d.worst).c_str(),
						     d.worst_scene.c_str());
			}
			std::fprintf(out, "\n");
		}
	}
}

} /* namespace autoexposure::bench */
