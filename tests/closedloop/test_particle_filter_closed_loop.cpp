/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * Issue 5's closed-loop criteria on paper 000's six cases (the simulator's
 * builtin room, sim/paper_cases.h), run as ae-bench --paper-cases runs
 * them (tools/bench/paper_cases_bench): the particle filter's N̄_cor is at
 * least 90 % of the sweep's in the first four cases and at least the
 * sweep's in the two combined ones, with at least 5× fewer probe frames
 * per decision (the median decision: the filter's first one is its full
 * scan); its median CPU time per decision at 640×480 is at most 10 ms.
 *
 * The paper's 640×480 and 100 frames per case that are not probes, so
 * that every scripted change happens (at 320×240 the vote threshold of
 * 100 leaves 3–4 correct lines a frame, too few to compare methods by);
 * about a minute of CPU. Prints the table (Table I's columns for the two
 * methods).
 * Cases that do not meet a criterion are known gaps: skipped with their
 * figures, failing the day they pass so that the entry gets removed.
 */
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "bench/paper_cases_bench.h"
#include "markdown_table.h"

using namespace autoexposure;
using bench::PaperMethod;
using bench::PaperRunResult;

namespace {

constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr int kFrames = 100;
constexpr int kCpuFrames = 30; /* at 640×480: the initial scan and 4–5 rounds */
constexpr double kFirstFourRatio = 0.9;
constexpr double kCombinedRatio = 1.0;
constexpr double kProbeFactor = 5.0;
constexpr double kMaxCpuMsPerDecision = 10.0;

/* The criteria a case is known not to meet yet, and why. */
struct KnownGap {
	const char *case_name;
	const char *reason;
};

/* None at the moment: after the final simulator and particle-filter changes
 * every case meets the criteria (docs/benchmarks.md, Table I). A case that
 * stops meeting them is listed here with the reason, and skipped with its
 * figures. */
const std::vector<KnownGap> kKnownGaps;

const char *known_gap(const std::string &name)
{
	for (const KnownGap &g : kKnownGaps)
		if (name == g.case_name)
			return g.reason;
	return nullptr;
}

MarkdownTable *const kTable = add_markdown_table(
	"| case | method | N̄_det | N̄_cor | frames | decisions | probes / decision (median) | "
	"CPU ms / decision (median) |\n"
	"|---|---|---|---|---|---|---|---|");

void add_row(const PaperRunResult &r)
{
	char row[256];
	std::snprintf(row, sizeof(row), "| %s | %s | %.1f | %.1f | %d | %d | %.1f | %.2f |",
		      r.case_name.c_str(), bench::paper_method_name(r.method), r.lines_detected_mean,
		      r.lines_correct_mean, r.frames, r.decisions, r.probe_frames_per_decision_median,
		      r.cpu_ms_per_decision_median);
	kTable->add_row(row);
}

bench::PaperRunOptions quick_options()
{
	bench::PaperRunOptions o;
	o.width = kWidth;
	o.height = kHeight;
	o.frames = kFrames;
	return o;
}

PaperRunResult run(const sim::PaperCase &c, PaperMethod method, const bench::PaperRunOptions &o)
{
	PaperRunResult r;
	std::string error;
	EXPECT_TRUE(bench::run_paper_case(c, method, o, &r, &error)) << error;
	add_row(r);
	return r;
}

bool available(PaperMethod method, std::string *why)
{
	return bench::make_paper_controller(method, why) != nullptr;
}

class ParticleFilterClosedLoop : public ::testing::TestWithParam<int>
{
};

TEST_P(ParticleFilterClosedLoop, LinesAsSweepsWithFewerProbes)
{
	const sim::PaperCase &c = sim::paper_cases()[GetParam()];
	std::string why;
	if (!available(PaperMethod::ParticleFilter, &why) || !available(PaperMethod::Sweep, &why))
		GTEST_SKIP() << why;
	const bench::PaperRunOptions o = quick_options();
	const PaperRunResult pf = run(c, PaperMethod::ParticleFilter, o);
	const PaperRunResult sweep = run(c, PaperMethod::Sweep, o);
	ASSERT_EQ(pf.output_frames, kFrames);
	ASSERT_EQ(sweep.output_frames, kFrames);
	ASSERT_GT(sweep.lines_correct_mean, 0.0) << "the sweep finds no correct line: no measure";

	const bool combined = c.name.find('+') != std::string::npos;
	const double ratio = combined ? kCombinedRatio : kFirstFourRatio;
	const bool lines_ok = pf.lines_correct_mean >= ratio * sweep.lines_correct_mean;
	const bool probes_ok = kProbeFactor * pf.probe_frames_per_decision_median <=
			       sweep.probe_frames_per_decision_median;
	char measured[256];
	std::snprintf(measured, sizeof(measured),
		      "N̄_cor %.2f (particle filter) against %.2f (sweep), need ≥ %.0f %%; probes per "
		      "decision %.1f against %.1f, need %.0f× fewer",
		      pf.lines_correct_mean, sweep.lines_correct_mean, 100.0 * ratio,
		      pf.probe_frames_per_decision_median, sweep.probe_frames_per_decision_median,
		      kProbeFactor);
	if (const char *gap = known_gap(c.name)) {
		if (lines_ok && probes_ok)
			ADD_FAILURE() << c.name << " now meets the criteria: remove the known gap. "
				      << measured;
		else
			GTEST_SKIP() << "known gap: " << gap << ". Measured: " << measured;
		return;
	}
	EXPECT_TRUE(lines_ok) << measured;
	EXPECT_TRUE(probes_ok) << measured;
}

std::string case_name(const ::testing::TestParamInfo<int> &info)
{
	std::string name = sim::paper_cases()[info.param].name;
	for (char &ch : name)
		if (ch == '-' || ch == '+')
			ch = '_';
	return name;
}

INSTANTIATE_TEST_SUITE_P(PaperCases, ParticleFilterClosedLoop,
			 ::testing::Range(0, static_cast<int>(sim::paper_cases().size())), case_name);

TEST(ParticleFilterClosedLoopCpu, MedianDecisionAt640x480WithinTenMs)
{
	std::string why;
	if (!available(PaperMethod::ParticleFilter, &why))
		GTEST_SKIP() << why;
	bench::PaperRunOptions o;
	o.width = 640;
	o.height = 480;
	o.frames = kCpuFrames;
	const PaperRunResult pf = run(*sim::find_paper_case("test-focus+test-exposure"),
				      PaperMethod::ParticleFilter, o);
	ASSERT_GT(pf.decisions, 2);
	/*
	 * The median decision (29 probe frames and the 5 frames held) took
	 * 3.6–4.2 ms of process() CPU with the one-pass Sobel histogram and the
	 * two-row working image, against 6.9–9.4 ms before them, in runs side
	 * by side, also two at once, on this shared 2-core machine
	 * (docs/performance.md): more than 2× under the budget.
	 */
	std::printf("particle filter at 640×480: median %.2f ms CPU per decision (mean %.2f ms over %d "
		    "decisions)\n",
		    pf.cpu_ms_per_decision_median, pf.cpu_ms_per_decision, pf.decisions);
#ifdef AE_SANITIZED
	GTEST_SKIP() << "time bound not checked in a sanitizer build";
#endif
	EXPECT_LE(pf.cpu_ms_per_decision_median, kMaxCpuMsPerDecision)
		<< "median CPU per decision over " << pf.decisions << " decisions (mean "
		<< pf.cpu_ms_per_decision << " ms; docs/performance.md)";
}

} /* namespace */
