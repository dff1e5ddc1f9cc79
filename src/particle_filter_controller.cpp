/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/particle_filter_controller.h"

#include <cmath>

#include "autoexposure/metrics/sobel_entropy.h"
#include "autoexposure/sweep_controller.h"

namespace autoexposure {

ParticleFilterController::ParticleFilterController()
{
	parameters_.add({"particles", 1.0, 10000.0, 40.0, "N, the number of particles"}, &count_);
	parameters_.add({"sigma-exposure", 0.0, 100.0, 2.0,
			 "σ_x of eq. 5: the exposure noise of a particle's move, in levels"},
			&sigma_e_);
	parameters_.add({"sigma-focus", 0.0, 100.0, 1.0,
			 "σ_y of eq. 5: the focus noise of a particle's move, in levels"},
			&sigma_f_);
	parameters_.add({"bc-sigma", 0.01, 10.0, 0.2,
			 "σ of eq. 6: exp(−(1 − BC)/(2σ²)) weighs a particle by how alike its gradient "
			 "histogram is to the appearance model's"},
			&bc_sigma_);
	/* The paper gives no α. At 0.5 the near-uniform appearance weights of
	 * alike cells pull the mean a level off the best cell (docs/benchmarks.md,
	 * Table I); 0.25 measured best there. */
	parameters_.add({"alpha", 0.0, 1.0, 0.25,
			 "alpha blending: share of the appearance weight (eq. 6); the rest is the "
			 "quality weight exp(−(h_max − h)/quality-temperature)"},
			&alpha_);
	parameters_.add({"quality-temperature", 1e-4, 100.0, 0.05,
			 "τ of the quality weight, bits of entropy of Sobel gradient"},
			&quality_temperature_);
	parameters_.add_switch("round-estimate", true,
			"on: the camera holds the grid cell nearest the weighted mean (eq. 9), as "
			"the paper's camera takes discrete levels and only cells were measured; "
			"off: the weighted mean itself (fractional levels interpolated)",
			&round_estimate_);
	parameters_.add({"settle-rounds", 0.0, 1000.0, 2.0,
			 "with a probe budget below 1: particle rounds in a row holding the same cell "
			 "after which the filter stops probing until held frames change beyond the "
			 "rescan thresholds (0: never stops)"},
			&settle_rounds_);
}

void ParticleFilterController::reset()
{
	scanning_ = true;
	rescan_ = false;
	scans_ = 0;
	decision_ = 0;
	same_rounds_ = 0;
	watching_ = false;
	appearance_.clear();
}

int ParticleFilterController::particle_cell(const Particle &p) const
{
	const int e = static_cast<int>(std::lround(p.e));
	const int f = static_cast<int>(std::lround(p.f));
	return grid_.cell(std::min(std::max(e, 0), grid_.exposure_levels() - 1),
			  std::min(std::max(f, 0), grid_.focus_levels() - 1));
}

void ParticleFilterController::next_round(std::vector<int> *cells)
{
	if (scanning_ || rescan_ || appearance_.empty()) {
		scanning_ = true;
		rescan_ = false;
		full_scan_cells(grid_, cells);
		return;
	}
	filter_.predict();
	for (const Particle &p : filter_.particles())
		cells->push_back(particle_cell(p)); /* ProbeSchedule keeps the distinct ones */
	/* The held cell too, so that finish_round() weighs a move against it
	 * on frames of the same round. */
	if (round_estimate_ && grid_.cell_of(estimate_) >= 0)
		cells->push_back(grid_.cell_of(estimate_));
}

void ParticleFilterController::finish_round(const ProbeSchedule &round)
{
	if (scanning_) {
		const int best = best_cell(round);
		if (best < 0)
			return; /* nothing measured: keep the estimate, scan again */
		scans_++;
		scanning_ = false;
		ParticleFilterParams p;
		p.count = static_cast<int>(count_);
		p.sigma_e = sigma_e_;
		p.sigma_f = sigma_f_;
		/* A new stream per scan from the seed: runs repeat decision by decision. */
		filter_.init(grid_.exposure_of(best), grid_.focus_of(best), grid_.exposure_levels(),
			     grid_.focus_levels(), p,
			     static_cast<std::uint64_t>(seed_) * 1000003u + static_cast<std::uint64_t>(scans_));
		appearance_ = round.measure(best)->histogram;
		appearance_entropy_ = round.measure(best)->entropy;
		estimate_ = grid_.cell_settings(best);
		same_rounds_ = 0;
		watching_ = false;
		return;
	}

	std::vector<Particle> &ps = filter_.particles();
	std::vector<double> &bc = bc_, &h = h_;
	std::vector<bool> &seen = seen_;
	bc.assign(ps.size(), 0.0);
	h.assign(ps.size(), 0.0);
	seen.assign(ps.size(), false);
	double best_bc = 0.0;
	bool any = false;
	for (std::size_t i = 0; i < ps.size(); i++) {
		const CellMeasure *m = round.measure(particle_cell(ps[i]));
		if (!m)
			continue;
		seen[i] = true;
		any = true;
		bc[i] = bhattacharyya_coefficient(m->histogram, appearance_);
		h[i] = m->entropy;
		best_bc = std::max(best_bc, bc[i]);
	}
	if (!any)
		return;
	/* Unmeasured particles (frames lost) get neither weight term. */
	for (std::size_t i = 0; i < ps.size(); i++)
		if (!seen[i]) {
			bc[i] = -HUGE_VAL;
			h[i] = -HUGE_VAL;
		}
	ParticleFilter::blend_weights(bc, h, bc_sigma_, alpha_, quality_temperature_, &weights_);
	filter_.set_weights(weights_);
	double e = 0.0, f = 0.0;
	filter_.estimate(&e, &f);
	filter_.update_velocities();
	const CellMeasure *top = round.measure(particle_cell(ps[static_cast<std::size_t>(filter_.max_weight_index())]));
	if (top) {
		appearance_ = top->histogram;
		appearance_entropy_ = top->entropy;
	}
	filter_.resample();
	const ExposureSettings previous = estimate_;
	/* eq. 8 above used the continuous mean; the held setting is a cell unless asked. */
	if (round_estimate_) {
		estimate_ = grid_.settings(std::round(e), std::round(f));
		/* Near the sharpest focus the cells are alike in appearance and
		 * the weighted mean wanders in focus round to round: a move in
		 * focus alone is taken only if this round measured the new cell
		 * no worse than the held one. */
		const int held_cell = grid_.cell_of(previous);
		const int moved_cell = grid_.cell_of(estimate_);
		const CellMeasure *held = round.measure(held_cell);
		const CellMeasure *moved = round.measure(moved_cell);
		if (held && moved && moved_cell != held_cell &&
		    grid_.exposure_of(moved_cell) == grid_.exposure_of(held_cell) &&
		    moved->entropy < held->entropy)
			estimate_ = previous;
	} else {
		estimate_ = grid_.settings(e, f);
	}
	decision_++;
	if (1.0 - best_bc > rescan_threshold_)
		rescan_ = true;
	const bool same = std::fabs(exposure_value_us(estimate_) / exposure_value_us(previous) - 1.0) < 1e-6 &&
			  std::fabs(estimate_.focus - previous.focus) < 1e-9;
	same_rounds_ = same ? same_rounds_ + 1 : 0;
	/* Only under a budget: at 1 the rounds go on, as in the paper. */
	watching_ = probes_limited() && settle_rounds_ >= 1.0 && !rescan_ &&
		    same_rounds_ >= static_cast<int>(settle_rounds_);
}

bool ParticleFilterController::held_frame(const CellMeasure &m)
{
	if (!held_frames_moved(m, appearance_, appearance_entropy_))
		return false;
	if (probes_limited()) {
		/* Under a budget a full scan takes 1/budget times as long: track the
		 * scene from here, by what it looks like now, with particle rounds
		 * (finish_round still rescans when no particle comes near). */
		watching_ = false;
		same_rounds_ = 0;
		appearance_ = m.histogram;
		appearance_entropy_ = m.entropy;
		return true;
	}
	rescan_ = true;
	return true;
}

} /* namespace autoexposure */
