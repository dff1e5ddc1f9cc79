/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "autoexposure/image_view.h"
#include "autoexposure/sim/closed_loop.h"
#include "result_table.h"

namespace autoexposure::bench {

/**
 * The program that draws the report's plots. AE_BENCH_GNUPLOT names it
 * (default: gnuplot, looked up on PATH); "none", or a program that does not
 * run, leaves the report without plots but with their CSV and scripts.
 */
struct Plotter {
	std::string program;  /**< empty: no plotter */
	std::string terminal; /**< pngcairo where gnuplot has it, else png */
	std::string why_none; /**< why there is no plotter, for report.md */

	static Plotter find();
};

/** What report.md says about the run besides its data. */
struct ReportContext {
	std::string command; /**< as run, without absolute paths (command_line()) */
	double seconds = 0.0;
	/** Writes the benchmark's markdown tables (the --md output). */
	std::function<void(std::FILE *)> tables;
};

/**
 * `ae-bench --report DIR`: report.md with the tables and, per scene, three
 * figures — exposure and metric / oracle against frame for every run, the
 * oracle's metric-against-exposure sweep with the oracle and each run's
 * settled point marked, and a contact sheet of the oracle frames and the
 * frames the runs settled on (paper 002's Fig. 5) — plus the tracked-feature
 * bars of paper 002's Fig. 11a. Plots are gnuplot scripts over CSV files
 * written beside them, so they can be redrawn or plotted otherwise; contact
 * sheets are drawn with OpenCV. Nothing written names an absolute path.
 */
class Report
{
public:
	/** The oracle of @p algorithm on @p scene: its sweep and frame. */
	void add_oracle(const std::string &scene, const std::string &algorithm,
			const sim::Oracle &oracle, const std::vector<sim::Oracle> &probes,
			const ImageView &frame);
	/**
	 * A run whose row in the table is @p row (start_label, final_ratio and
	 * the KLT columns are read from it); @p settled is its last frame.
	 */
	void add_run(const std::string &scene, const std::string &algorithm, std::size_t row,
		     const std::vector<sim::LoopFrame> &frames, int final_frames,
		     const ImageView &settled);

	/** Writes everything into @p dir (created); false and *error on failure. */
	bool write(const std::string &dir, const ResultTable &table, const ReportContext &context,
		   const Plotter &plotter, std::string *error) const;

	/** argv as a command line: the program by its name, absolute paths made relative
	 * to the working directory. */
	static std::string command_line(int argc, char **argv);

private:
	struct OracleEntry {
		std::string algorithm;
		sim::Oracle oracle;
		std::vector<sim::Oracle> probes;
		cv::Mat tile;
	};
	struct RunEntry {
		std::string algorithm;
		std::size_t row = 0;
		std::vector<double> exposure_value_us; /**< per frame */
		std::vector<double> metric_ratio;      /**< per frame, metric / oracle */
		double settled_exposure_value_us = 0.0; /**< geometric mean of the final frames */
		double settled_exposure_us = 0.0;       /**< shutter of the last frame */
		cv::Mat tile;
	};
	struct Scene {
		std::string label;
		std::vector<OracleEntry> oracles;
		std::vector<RunEntry> runs;
	};

	Scene &scene(const std::string &label);
	const OracleEntry *oracle_of(const Scene &scene, const std::string &algorithm) const;
	std::vector<std::string> algorithms() const;

	std::vector<Scene> scenes_;
};

} /* namespace autoexposure::bench */
