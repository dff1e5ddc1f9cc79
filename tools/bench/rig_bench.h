/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "autoexposure/controller.h"
#include "autoexposure/sim/scene_source.h"
#include "result_table.h"

namespace autoexposure::bench {

/**
 * ae-bench --rig (issue 20): two simulated cameras on the left and the
 * right half of one scene, each metered by its own ExposureLoop as the
 * element's is, both members of one Rig that decides for them; a request
 * takes effect control_delay frames after it is written, on each camera.
 */
struct RigRunOptions {
	int width = 320; /**< of each camera */
	int height = 240;
	int frames = 60;
	unsigned control_delay = 3;
	std::uint32_t seed = 11; /**< camera c's noise: seed + c */
	/** The cameras' rate: the shutter goes up to its period, then gain. */
	double fps = 15.0;
	double gain_max_db = 24.0;
	double start_exposure_us = 300.0; /**< both cameras, 0 dB */
	/** The joint metric must stay ≥ min_ratio of its oracle from this frame on. */
	int converge_within = 30;
	double min_ratio = 0.95;
	int noise_frames = 4; /**< noise draws each metric is averaged over */
	int sweep_steps = 64; /**< of the oracle's exposure-value sweep */
};

/** One camera's row, or the joint one. */
struct RigCameraResult {
	std::string camera; /**< "left half", "right half", "both (joint)" */
	double alone_ev_us = 0.0;  /**< the best exposure value of its own oracle */
	double alone_metric = 0.0;
	double rig_metric = 0.0;   /**< at the rig's final setting (the last frame not a probe) */
	/**
	 * Its metric at the rig's setting over its best alone (1: as good); the
	 * joint row: the worst from converge_within on over the joint oracle.
	 */
	double ratio = 0.0;
};

struct RigRunResult {
	std::string scene;
	Algorithm algorithm = Algorithm::Mean;
	int frames = 0;
	/** Frames the two cameras took with different settings (must be 0). */
	int frames_apart = 0;
	/** The first frame from which the joint metric stays ≥ min_ratio of the
	 * joint oracle on every frame that is not a probe; −1: never. */
	int converged_frame = -1;
	/** Frames the rig's controller took as probes (its output on their
	 * instant): left out of the convergence and the final setting. */
	int probe_frames = 0;
	/** No frames apart, converged within converge_within frames (issue 20's criterion). */
	bool meets_criterion = false;
	double final_ev_us = 0.0;
	unsigned members = 0; /**< as the rig's last answer gave */
	std::vector<RigCameraResult> cameras; /**< left, right, joint */
	std::string warnings;                 /**< what the rig warned of */
};

/**
 * Runs the rig on @p scene (the label @p label) with @p algorithm. False
 * and *error when the controller does not exist.
 */
bool run_rig(const std::shared_ptr<const sim::SceneSource> &scene, const std::string &label,
	     Algorithm algorithm, const RigRunOptions &options, RigRunResult *result,
	     std::string *error);

/** The columns of a row (CSV and markdown). */
std::vector<Column> rig_result_columns();
/** @p r as three rows of @p table (left, right, joint). */
void add_rig_result_rows(ResultTable *table, const RigRunResult &r);

} /* namespace autoexposure::bench */
