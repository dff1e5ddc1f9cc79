/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstddef>
#include <vector>

namespace autoexposure {

/** Coefficients and bounds of a NelderMead search. */
struct NelderMeadOptions {
	double reflection = 1.0;  /**< α: x_r = c + α (c − x_worst) */
	double expansion = 2.0;   /**< γ: x_e = c + γ (x_r − c) */
	double contraction = 0.5; /**< ρ: x_oc = c + ρ (x_r − c), x_ic = c + ρ (x_worst − c) */
	double shrink = 0.5;      /**< σ: x_i = x_best + σ (x_i − x_best) */
	/** The box every point asked for lies in; empty: unbounded. Sizes must match the start point. */
	std::vector<double> lower;
	std::vector<double> upper;
	/**
	 * Largest distance per coordinate of a new point from the best vertex
	 * (before it is clamped to the box); empty or ≤ 0: unbounded. Bounds the
	 * steps a camera is asked to take.
	 */
	std::vector<double> max_step;
};

/**
 * Nelder-Mead minimisation in ask-tell form, for objectives that cost one
 * camera frame per evaluation: ask() names the one point whose value is
 * wanted next and stays the same until tell() gives it. The standard
 * algorithm (Lagarias et al. 1998; the thesis' Appendix B with its own
 * coefficients passed through NelderMeadOptions): initial simplex x0 and
 * x0 + step_k e_k; each iteration reflects the worst vertex through the
 * centroid of the others, then expands, contracts outside or inside, or
 * shrinks all vertices towards the best (n evaluations). Every point is
 * limited to max_step from the best vertex and clamped to the box; a start
 * step that the box would cancel is taken the other way. Minimises: pass
 * −score to maximise.
 */
class NelderMead
{
public:
	enum class Phase { Idle, Init, Reflect, Expand, OutsideContraction, InsideContraction, Shrink };

	/** Starts a new search; x0 is asked for first. */
	void start(const std::vector<double> &x0, const std::vector<double> &steps,
		   const NelderMeadOptions &options);
	/** Starts a new search with x0's value already known (the frame at hand). */
	void start(const std::vector<double> &x0, double f0, const std::vector<double> &steps,
		   const NelderMeadOptions &options);
	void stop() { phase_ = Phase::Idle; }

	bool running() const { return phase_ != Phase::Idle; }
	Phase phase() const { return phase_; }
	std::size_t dimensions() const { return x0_.size(); }

	/** The point whose value is wanted next (the start point when idle). */
	const std::vector<double> &ask() const { return trial_; }
	/** The value at ask(); non-finite values count as +∞. */
	void tell(double value);

	/** The best vertex evaluated so far and its value (+∞ before any). */
	const std::vector<double> &best() const;
	double best_value() const;
	/** The vertices, best first, once the initial simplex is evaluated. */
	const std::vector<std::vector<double>> &vertices() const { return x_; }
	const std::vector<double> &values() const { return f_; }

	/** max_i max_k |x_i,k − x_best,k| over the evaluated simplex; +∞ until it is complete. */
	double size() const;
	bool converged(double tolerance) const { return size() <= tolerance; }
	int evaluations() const { return evaluations_; }

private:
	void sort();
	void next_iteration();
	void replace_worst(const std::vector<double> &x, double f);
	void begin_shrink();
	std::vector<double> bounded(std::vector<double> x) const;
	std::vector<double> along(const std::vector<double> &from, const std::vector<double> &to,
				  double t) const; /**< from + t (to − from), bounded */

	NelderMeadOptions options_;
	std::vector<double> x0_;
	std::vector<std::vector<double>> x_; /**< n + 1 vertices, best first after sort() */
	std::vector<double> f_;
	std::size_t evaluated_ = 0;          /**< vertices with a value (Init, Shrink) */
	std::vector<double> centroid_;
	std::vector<double> reflected_;
	double reflected_value_ = 0.0;
	std::vector<double> trial_;
	Phase phase_ = Phase::Idle;
	int evaluations_ = 0;
};

} /* namespace autoexposure */
