/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cmath>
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

/**
 * A grouped bar chart: a group of bars per case along x, a bar per method in
 * each group, optionally with ± error bars. The report draws the KLT bars
 * (paper 002's Fig. 11a) and the detection ratio with it; other per case ×
 * per method figures (the particle filter's Table I, N_cor) are meant to.
 */
struct BarChart {
	std::string name;    /**< file stem: NAME.csv, NAME.gp, NAME.png */
	std::string title;   /**< above the plot */
	std::string y_label; /**< with its unit */
	std::vector<std::string> cases;   /**< the groups, left to right */
	std::vector<std::string> methods; /**< the bars of a group, in order */
	/** values[case][method]; NaN: no bar (the slot stays empty). */
	std::vector<std::vector<double>> values;
	/**
	 * Half-lengths of the error bars, shaped as values; empty: no error bars.
	 * A NaN is drawn as 0 (gnuplot drops a bar whose error cell is empty).
	 */
	std::vector<std::vector<double>> errors;
	double y_min = 0.0;
	double y_max = std::nan(""); /**< NaN: to the largest bar */

	/**
	 * The mean of @p value_key (and of @p error_key, when given) of the
	 * rows of @p table per @p case_key × @p method_key, over the rows where
	 * the value is a number (the start ratios); cases and methods in order
	 * of first appearance. Cases without any value are left out.
	 */
	static BarChart from_table(const ResultTable &table, const std::string &case_key,
				   const std::string &method_key, const std::string &value_key,
				   const std::string &error_key = "");
};

/**
 * Writes @p chart as DIR/NAME.csv (column "case", then per method a value
 * column named after it and, with errors, a "METHOD error" column) and the
 * gnuplot script DIR/NAME.gp that draws DIR/NAME.png from it; @p colours[i]
 * ("#rrggbb") colours methods[i] (missing: the report's palette in order).
 * Draws nothing: Report::write() runs the scripts. False and *error when a
 * file cannot be written or the chart's shape is inconsistent.
 */
bool write_bar_chart(const std::string &dir, const BarChart &chart, const Plotter &plotter,
		     const std::vector<std::string> &colours, std::string *error);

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
 * frames the runs settled on (paper 002's Fig. 5) — plus bar charts
 * (BarChart): the tracked features of paper 002's Fig. 11a where the camera
 * moved, the detection ratio where there was a tag, and any added. Plots are gnuplot scripts over CSV files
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

	/**
	 * A bar chart of its own section in report.md (heading @p heading, then
	 * @p text, then the figure), drawn with the others, method colours as in
	 * every figure; after the tracked-feature and detection figures.
	 */
	void add_chart(const BarChart &chart, const std::string &heading, const std::string &text);

	/** Writes everything into @p dir (created); false and *error on failure. */
	bool write(const std::string &dir, const ResultTable &table, const ReportContext &context,
		   const Plotter &plotter, std::string *error) const;

	/** argv as a command line: the program by its name; an absolute path (an
	 * argument, or one after `WORD:` or `WORD=`) relative to @p report_dir
	 * when within that folder's parent, else `<...>/NAME`. */
	static std::string command_line(int argc, char **argv, const std::string &report_dir);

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

	struct ChartEntry {
		BarChart chart;
		std::string heading;
		std::string text;
	};

	/* What every file of one write() shares, and one scene's start labels
	 * (both in report.cpp). */
	struct Output;
	struct SceneStarts;
	static bool write_trace(Output &out, const Scene &s, const SceneStarts &starts,
				const std::string &name, std::string *error);
	static bool write_sweep(Output &out, const Scene &s, const SceneStarts &starts,
				const std::string &name, std::string *error);
	static bool write_contact_sheet(const Output &out, const Scene &s,
					const SceneStarts &starts, const std::string &file,
					std::string *error);
	/* The tracked-feature and detection charts, then those added. */
	std::vector<ChartEntry> all_charts(const ResultTable &table) const;

	std::vector<Scene> scenes_;
	std::vector<ChartEntry> charts_;
};

} /* namespace autoexposure::bench */
