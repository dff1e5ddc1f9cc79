/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <vector>

#include "autoexposure/grid_search_controller.h"
#include "autoexposure/particle_filter.h"

namespace autoexposure {

/**
 * Joint auto-exposure and auto-focus with a particle filter (Nguyen &
 * Jeon, paper 000; ALGORITHMS.md §7).
 *
 * Initial step: a full scan of the exposure × focus grid (as `sweep`); the
 * cell with the highest entropy of Sobel gradient h seeds the filter (all
 * N particles there, zero velocity) and the appearance model q (its
 * gradient histogram). Each later decision:
 *  1. predict (eq. 5): particles move by their velocity plus N(0, σ_e²),
 *     N(0, σ_f²) levels, clamped to the grid;
 *  2. probe: each particle is rounded to its nearest cell and only the
 *     DISTINCT cells get a frame (probe frames), the held cell among them;
 *  3. weigh (eq. 6–7, blended): particle i of cell c gets
 *     α · a_i / Σa + (1 − α) · b_i / Σb, a_i = eq. 6 of the Bhattacharyya
 *     coefficient between c's histogram and q (σ = bc-sigma), b_i =
 *     exp(−(h_max − h_c)/τ) the quality (τ = quality-temperature bits);
 *  4. estimate (eq. 9), the weighted mean of the particles' (continuous)
 *     levels; the camera holds its nearest cell (round-estimate = 1, the
 *     paper's camera takes discrete levels and only cells were measured;
 *     0: the fractional levels) for hold-frames frames; a move of that
 *     cell in focus alone is taken only if this round measured the new
 *     cell's h no lower than the held one's (alike cells near the sharpest
 *     focus otherwise let the mean wander between neighbours);
 *  5. velocities (eq. 8) from the change of the estimate, appearance model
 *     ← the histogram of the max-weight particle's cell, resample.
 * Re-scan: a full scan again when frames held at the estimate differ from
 * the appearance model for rescan-frames frames in a row: 1 − BC(their
 * histogram, q) above rescan-threshold, or their h below (1 −
 * rescan-entropy-drop) × the h of q's cell (a light change can leave the
 * gradient histograms alike in BC while the entropy halves); or when no
 * particle's cell reaches BC ≥ 1 − rescan-threshold (the scene changed
 * beyond what the particles can follow).
 * Watching (probe budget below 1 only, so the paper's runs are unchanged):
 * once settle-rounds particle rounds in a row held the same cell, the
 * scene counts as still and the estimate is held without probes (state
 * Locked) until held frames move beyond the same rescan thresholds. Under
 * a budget such held frames (watching or not) make the held frame's
 * histogram the appearance model and particle rounds resume from the
 * estimate, instead of a full scan (1/budget times longer); a full scan
 * only when no particle comes near.
 * Deterministic given `seed`.
 */
class ParticleFilterController : public GridSearchController
{
public:
	ParticleFilterController();

	const char *name() const override { return "particle-filter"; }

	const ParticleFilter &filter() const { return filter_; }
	/** Full scans so far (the initial one included). */
	int scans() const { return scans_; }
	const std::vector<double> &appearance() const { return appearance_; }

protected:
	void next_round(std::vector<int> *cells) override;
	void finish_round(const ProbeSchedule &round) override;
	bool held_frame(const CellMeasure &m) override;
	void reset() override;
	bool keep_holding() const override { return watching_; }

private:
	int particle_cell(const Particle &p) const;

	ParticleFilter filter_;
	std::vector<double> appearance_; /**< q */
	double appearance_entropy_ = 0.0; /**< h of the cell q came from */
	bool scanning_ = true;
	bool rescan_ = false;
	int scans_ = 0;
	int decision_ = 0;
	int same_rounds_ = 0; /**< particle rounds in a row that held the same cell */
	bool watching_ = false;
	/* finish_round()'s per-particle terms, memory kept from round to round. */
	std::vector<double> bc_, h_, weights_;
	std::vector<bool> seen_;

	double count_ = 40.0;
	double sigma_e_ = 2.0;
	double sigma_f_ = 1.0;
	double bc_sigma_ = 0.2;
	double alpha_ = 0.25;
	double quality_temperature_ = 0.05;
	bool round_estimate_ = true;
	double settle_rounds_ = 2.0;
};

} /* namespace autoexposure */
