/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "autoexposure/controller.h"
#include "autoexposure/sim/closed_loop.h"
#include "result_table.h"

namespace autoexposure::bench {

/*
 * `ae-bench --task-measures` (issue 17): every method judged by what a
 * vision stack gets from its final frames, each measure against the best
 * setting a sweep of the same scene finds for that same measure:
 *  - FAST corners (cv::FastFeatureDetector, threshold 20, non-maximum
 *    suppression, 9-of-16) and Shi-Tomasi corners (FeatureCounter's
 *    settings, those scoring at least an absolute floor) on the still scene;
 *  - AprilTag detections (the share of frames with the tag found) on the
 *    still scene with a tag placed in it, the detections fed back;
 *  - KLT tracks passing the RANSAC homography check (FeatureTracker) under
 *    a pan of the same scene;
 *  - the method's own metric against its oracle, as ae-bench's runs.
 * Every measure's sweep is the oracle's grid (OracleSweep: log shutter ×
 * gains, then a finer look around that measure's best), on the view and
 * the noise of the run's last frames. A run is measured on its last
 * final_frames frames that are not probes, in its second half.
 */

/** Where the still runs' tag is, when a scene names none (--target). */
inline constexpr const char *kTaskTarget = "tag,id=0,x=0.22,y=0.7,size=0.3";
/** The motion of the KLT runs. */
inline constexpr const char *kTaskPan = "pan,speed=2";

struct TaskScene {
	std::string label;  /**< the scene column */
	std::string spec;   /**< as SceneSource::open takes it */
	std::string target; /**< TargetScript of the still runs; empty: kTaskTarget */
};

struct TaskOptions {
	std::vector<Algorithm> algorithms;
	std::vector<double> start_ratios{0.01, 100.0}; /**< × the own-metric oracle, at 0 dB */
	int width = 320;
	int height = 240;
	int frames = 60;
	unsigned control_delay = 3;
	std::uint32_t seed = 11;
	sim::OracleSweep sweep; /**< the grid of every sweep, own oracle included */
	int final_frames = 3;   /**< final frames (KLT: frame pairs) each measure averages */
	std::string pan = kTaskPan;
};

/** The measures, in the tables' order. */
enum class TaskMeasure { Own, Fast, ShiTomasi, Klt, Tag };
inline constexpr TaskMeasure kTaskMeasures[] = {TaskMeasure::Own, TaskMeasure::Fast,
						TaskMeasure::ShiTomasi, TaskMeasure::Klt,
						TaskMeasure::Tag};

/** The CSV column of @p m's ratio to the best ("fast_ratio", …). */
const char *task_ratio_key(TaskMeasure m);
const char *task_measure_title(TaskMeasure m);

/** Every column of a row: scene × algorithm × start. */
std::vector<Column> task_columns();

/**
 * The held-out split: the scenes sorted by label (case folded), the first
 * in half A, the second in B, and so on alternately. 'A' or 'B' for
 * @p label among @p labels.
 */
char task_half(const std::vector<std::string> &labels, const std::string &label);

/**
 * Runs every algorithm of @p options on every scene, one row per scene ×
 * algorithm × start ratio into @p table (task_columns()), a line per run on
 * @p log (nullptr: quiet). False and *error when a scene or its tag cannot be
 * made.
 */
bool run_task_measures(const TaskOptions &options, const std::vector<TaskScene> &scenes,
		       ResultTable *table, std::string *error, std::FILE *log = stderr);

/**
 * Per method and measure over @p table's rows of @p half ('A', 'B'; 0:
 * all): the ratios' median, worst 10 % (the 10th percentile, rank
 * ⌈0.1 n⌉) and worst, with the worst run's scene.
 */
struct TaskDistribution {
	int runs = 0;
	double median = 0.0;
	double worst_tenth = 0.0;
	double worst = 0.0;
	std::string worst_scene;
};
TaskDistribution task_distribution(const ResultTable &table, const std::string &algorithm,
				   TaskMeasure m, char half = 0);

/** The ratio table (the worse start per scene × method), each sweep's best, and
 * the distributions: all scenes, half A, half B. */
void write_task_markdown(std::FILE *out, const ResultTable &table, const TaskOptions &options);

} /* namespace autoexposure::bench */
