/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * ae-bench --task-measures (tools/bench/task_measures.h), issue 17: on two
 * real scenes every method's FAST, Shi-Tomasi, KLT-inlier and tag ratios to
 * the best of each measure's sweep, and its own-metric ratio, stay within
 * kTolerance of the figures pinned below (a short run: 320×240, 40 frames,
 * a coarse sweep; particle-filter and sweep also after their scan, 300
 * frames); a change of a controller, the loop or the measures that
 * moves one fails here. The held-out split alternates over sorted names and
 * the distributions are the median, 10th percentile and minimum of the rows.
 * Skips when the shared data is absent. AE_TASK_MEASURES_PRINT=1 prints the
 * rows as the table below spells them (to pin new figures).
 */
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "../closedloop/scene_spec.h"
#include "bench/task_measures.h"

namespace {

using autoexposure::Algorithm;
using autoexposure::bench::ResultTable;
using autoexposure::bench::TaskMeasure;

/* Deterministic by seed; the margin is for other OpenCV builds and compilers. */
constexpr double kTolerance = 0.05;

struct Pinned {
	const char *scene;
	const char *algorithm;
	const char *start;
	double own, fast, shi_tomasi, klt, tag; /* NaN: not measured */
};

const double kNone = std::nan("");

/* Measured with the options of short_options(); regenerate with AE_TASK_MEASURES_PRINT=1. */
const Pinned kPinned[] = {
	{"Desk", "mean", "1/100×", 1.01, 0.68, 0.82, 0.90, 1.00},
	{"Desk", "mean", "100×", 1.01, 0.69, 0.83, 0.90, 1.00},
	{"Desk", "detection-focus", "1/100×", 0.99, kNone, kNone, kNone, 1.00},
	{"Desk", "detection-focus", "100×", 0.99, kNone, kNone, kNone, 1.00},
	{"Desk", "gamma-linear", "1/100×", 1.00, 1.00, 0.98, 1.00, 1.00},
	{"Desk", "gamma-linear", "100×", 1.00, 1.00, 0.99, 0.99, 1.00},
	{"Desk", "gamma-nonlinear", "1/100×", 1.00, 1.00, 0.98, 1.00, 1.00},
	{"Desk", "gamma-nonlinear", "100×", 1.00, 1.00, 0.99, 0.99, 1.00},
	{"Desk", "gradient-ascent", "1/100×", 0.99, 1.00, 0.98, 0.99, 1.00},
	{"Desk", "gradient-ascent", "100×", 0.99, 1.00, 0.97, 0.98, 1.00},
	{"Desk", "noise-aware", "1/100×", 1.00, 0.59, 0.78, 0.97, 1.00},
	{"Desk", "noise-aware", "100×", 1.01, 0.58, 0.79, 0.81, 1.00},
	{"Desk", "particle-filter", "1/100×", 0.35, 0.00, 0.00, 0.00, 0.00},
	{"Desk", "particle-filter", "100×", 0.35, 0.00, 0.00, 0.00, 0.00},
	{"Desk", "sweep", "1/100×", 0.35, 0.00, 0.00, 0.00, 0.00},
	{"Desk", "sweep", "100×", 0.35, 0.00, 0.00, 0.00, 0.00},
	{"bridge", "mean", "1/100×", 0.98, 0.70, 0.86, 0.86, 1.00},
	{"bridge", "mean", "100×", 0.96, 0.70, 0.86, 0.87, 1.00},
	{"bridge", "detection-focus", "1/100×", 0.97, kNone, kNone, kNone, 1.00},
	{"bridge", "detection-focus", "100×", 0.97, kNone, kNone, kNone, 1.00},
	{"bridge", "gamma-linear", "1/100×", 0.99, 0.89, 0.97, 0.96, 1.00},
	{"bridge", "gamma-linear", "100×", 0.99, 0.89, 0.97, 0.94, 1.00},
	{"bridge", "gamma-nonlinear", "1/100×", 0.99, 0.89, 0.97, 0.96, 1.00},
	{"bridge", "gamma-nonlinear", "100×", 0.99, 0.89, 0.97, 0.94, 1.00},
	{"bridge", "gradient-ascent", "1/100×", 0.88, 0.88, 0.96, 0.95, 1.00},
	{"bridge", "gradient-ascent", "100×", 0.88, 0.88, 0.96, 0.95, 1.00},
	{"bridge", "noise-aware", "1/100×", 0.99, 0.50, 0.69, 0.03, 1.00},
	{"bridge", "noise-aware", "100×", 0.99, 0.52, 0.71, 0.13, 1.00},
	{"bridge", "particle-filter", "1/100×", 0.15, 0.00, 0.00, 0.00, 0.00},
	{"bridge", "particle-filter", "100×", 0.15, 0.00, 0.00, 0.00, 0.00},
	{"bridge", "sweep", "1/100×", 0.15, 0.00, 0.00, 0.00, 0.00},
	{"bridge", "sweep", "100×", 0.15, 0.00, 0.00, 0.00, 0.00},
};

autoexposure::bench::TaskOptions short_options()
{
	autoexposure::bench::TaskOptions o;
	o.algorithms = {Algorithm::Mean,           Algorithm::DetectionFocus, Algorithm::GammaLinear,
			Algorithm::GammaNonlinear, Algorithm::GradientAscent, Algorithm::NoiseAware,
			Algorithm::ParticleFilter, Algorithm::Sweep};
	o.frames = 40;
	o.sweep.steps = 24;
	o.sweep.refine_steps = 8;
	o.sweep.gains_db = {0.0, 12.0};
	return o;
}

/* Runs Desk and bridge with @p o and checks every row against @p pinned. */
void expect_pinned(const autoexposure::bench::TaskOptions &o, const Pinned *pinned,
		   std::size_t count)
{
	std::vector<autoexposure::bench::TaskScene> scenes;
	for (const Scene &s : {Scene{"Desk", "hdr/openexr/ScanLines/Desk.exr"},
			       Scene{"bridge", "hdr/polyhaven/bridge.exr"}}) {
		std::string why;
		const std::string spec = scene_spec(s, &why);
		if (spec.empty())
			GTEST_SKIP() << why;
		scenes.push_back({s.name, spec, ""});
	}
	ResultTable table;
	std::string error;
	ASSERT_TRUE(autoexposure::bench::run_task_measures(o, scenes, &table, &error, nullptr))
		<< error;
	const char *keys[] = {"own_ratio", "fast_ratio", "shi_tomasi_ratio", "klt_ratio", "tag_ratio"};
	if (std::getenv("AE_TASK_MEASURES_PRINT"))
		for (std::size_t r = 0; r < table.rows(); r++) {
			std::printf("\t{\"%s\", \"%s\", \"%s\"", table.text(r, "scene").c_str(),
				    table.text(r, "algorithm").c_str(), table.text(r, "start_label").c_str());
			for (const char *k : keys) {
				const double v = table.number(r, k);
				if (std::isnan(v))
					std::printf(", kNone");
				else
					std::printf(", %.2f", v);
			}
			std::printf("},\n");
		}
	ASSERT_EQ(table.rows(), count);
	for (std::size_t r = 0; r < table.rows(); r++) {
		const Pinned &p = pinned[r];
		const double want[] = {p.own, p.fast, p.shi_tomasi, p.klt, p.tag};
		EXPECT_EQ(table.text(r, "scene"), p.scene);
		EXPECT_EQ(table.text(r, "algorithm"), p.algorithm);
		EXPECT_EQ(table.text(r, "start_label"), p.start);
		for (int k = 0; k < 5; k++) {
			const double v = table.number(r, keys[k]);
			if (std::isnan(want[k])) {
				EXPECT_TRUE(std::isnan(v)) << p.scene << " " << p.algorithm << " " << keys[k];
				continue;
			}
			EXPECT_NEAR(v, want[k], kTolerance)
				<< p.scene << " " << p.algorithm << " from " << p.start << ": " << keys[k];
		}
		/* Every best is a setting the sweep found: a ratio is of a positive count. */
		EXPECT_GT(table.number(r, "tag_best"), 0.0) << p.scene;
	}
}

TEST(TaskMeasures, TwoScenesPerMethodKeepTheirFigures)
{
	expect_pinned(short_options(), kPinned, std::size(kPinned));
}

/*
 * The probing methods scan longer than 40 frames (every frame of the short
 * run's second half is a probe, so it scores 0): here with 300.
 */
const Pinned kPinnedProbing[] = {
	{"Desk", "particle-filter", "1/100×", 0.72, 0.43, 0.60, 0.95, 1.00},
	{"Desk", "particle-filter", "100×", 0.72, 0.43, 0.60, 0.95, 1.00},
	{"Desk", "sweep", "1/100×", 0.23, 0.43, 0.61, 0.80, 1.00},
	{"Desk", "sweep", "100×", 0.23, 0.43, 0.61, 0.80, 1.00},
	{"bridge", "particle-filter", "1/100×", 0.45, 0.80, 0.88, 0.88, 1.00},
	{"bridge", "particle-filter", "100×", 0.45, 0.80, 0.88, 0.88, 1.00},
	{"bridge", "sweep", "1/100×", 0.19, 0.80, 0.87, 0.93, 1.00},
	{"bridge", "sweep", "100×", 0.19, 0.80, 0.87, 0.93, 1.00},
};

TEST(TaskMeasures, ProbingMethodsAfterTheirScanKeepTheirFigures)
{
	autoexposure::bench::TaskOptions o = short_options();
	o.algorithms = {Algorithm::ParticleFilter, Algorithm::Sweep};
	o.frames = 300;
	expect_pinned(o, kPinnedProbing, std::size(kPinnedProbing));
}

TEST(TaskMeasures, HeldOutSplitAlternatesOverSortedNames)
{
	const std::vector<std::string> labels = {"studio", "Desk", "bridge", "builtin", "Cannon"};
	/* Sorted case folded: bridge, builtin, Cannon, Desk, studio. */
	EXPECT_EQ(autoexposure::bench::task_half(labels, "bridge"), 'A');
	EXPECT_EQ(autoexposure::bench::task_half(labels, "builtin"), 'B');
	EXPECT_EQ(autoexposure::bench::task_half(labels, "Cannon"), 'A');
	EXPECT_EQ(autoexposure::bench::task_half(labels, "Desk"), 'B');
	EXPECT_EQ(autoexposure::bench::task_half(labels, "studio"), 'A');
}

TEST(TaskMeasures, DistributionIsMedianTenthPercentileAndWorst)
{
	ResultTable table;
	table.add_columns(autoexposure::bench::task_columns());
	/* Ten rows of mean: 0.1 .. 1.0 over scenes s1 .. s10, half by parity. */
	for (int i = 1; i <= 10; i++) {
		table.begin_row();
		table.set("scene", "s" + std::to_string(i));
		table.set("half", std::string(1, i % 2 ? 'A' : 'B'));
		table.set("algorithm", "mean");
		table.set("fast_ratio", 0.1 * i);
	}
	const auto all = autoexposure::bench::task_distribution(table, "mean", TaskMeasure::Fast);
	EXPECT_EQ(all.runs, 10);
	EXPECT_NEAR(all.median, 0.55, 1e-9);
	EXPECT_NEAR(all.worst_tenth, 0.1, 1e-9);
	EXPECT_NEAR(all.worst, 0.1, 1e-9);
	EXPECT_EQ(all.worst_scene, "s1");
	const auto b = autoexposure::bench::task_distribution(table, "mean", TaskMeasure::Fast, 'B');
	EXPECT_EQ(b.runs, 5);
	EXPECT_NEAR(b.median, 0.6, 1e-9);
	EXPECT_NEAR(b.worst, 0.2, 1e-9);
	EXPECT_EQ(b.worst_scene, "s2");
	EXPECT_EQ(autoexposure::bench::task_distribution(table, "sweep", TaskMeasure::Fast).runs, 0);
}

} /* namespace */
