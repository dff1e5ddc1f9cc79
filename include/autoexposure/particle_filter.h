/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <random>
#include <vector>

namespace autoexposure {

/** One sample of the state x = [e, f, ė, ḟ] (Nguyen & Jeon eq. 4), in levels. */
struct Particle {
	double e = 0.0;  /**< exposure level (0 = darkest) */
	double f = 0.0;  /**< focus level (0 = focus_min) */
	double de = 0.0; /**< exposure velocity, levels per decision */
	double df = 0.0; /**< focus velocity, levels per decision */
	double weight = 0.0;
};

struct ParticleFilterParams {
	int count = 40;          /**< N */
	double sigma_e = 2.0;    /**< σ_x of eq. 5, exposure levels */
	double sigma_f = 1.0;    /**< σ_y of eq. 5, focus levels */
	double velocity_jitter = 0.5; /**< the 0.5 of eq. 8 */
};

/**
 * The sampling-importance-resampling filter of Nguyen & Jeon §III over
 * exposure and focus levels, without images: the controller measures the
 * particles' frames and hands in their weights. One decision k is
 *   predict()            eq. 5: x_k = x_{k−1} + ẋ_{k−1} + u, u ~ N(0, σ²)
 *   set_weights()        eq. 6–7 and the blend (see blend_weights())
 *   estimate()           eq. 9: x̄_k = Σ w_k^i x_k^i (normalised weights)
 *   update_velocities()  eq. 8: ẋ_k^i = Δ + 0.5 Δ u^i, Δ = x̄_k − x̄_{k−1}
 *   resample()           systematic resampling, N kept, weights 1/N
 * Positions stay within [0, levels − 1] on each axis (clamped after the
 * move). Deterministic for a given seed.
 */
class ParticleFilter
{
public:
	/** All N particles at (@p e, @p f) with zero velocity and weight 1/N; x̄ = (e, f). */
	void init(double e, double f, int exposure_levels, int focus_levels,
		  const ParticleFilterParams &params, std::uint64_t seed);

	void predict();
	/** Normalises @p weights (≥ 0, one per particle) into the particles; uniform when all 0. */
	void set_weights(const std::vector<double> &weights);
	/** Eq. 9 over the current weights; also remembers it as x̄_k for update_velocities(). */
	void estimate(double *e, double *f);
	/** Eq. 8 with Δ = the last estimate() − the one before it. */
	void update_velocities();
	void resample();

	/** The particle with the largest weight (the first of equals). */
	int max_weight_index() const;

	const std::vector<Particle> &particles() const { return particles_; }
	std::vector<Particle> &particles() { return particles_; }
	double mean_e() const { return mean_e_; }
	double mean_f() const { return mean_f_; }
	double previous_mean_e() const { return prev_mean_e_; }
	double previous_mean_f() const { return prev_mean_f_; }

	/** Eq. 6: exp(−(1 − bc) / (2σ²)) / (√(2π) σ). */
	static double bhattacharyya_weight(double bc, double sigma);

	/**
	 * The integrated similarity of each particle: the appearance weights
	 * (eq. 6 of each BC) and the quality weights exp(−(h_max − h_i)/τ)
	 * (h the entropy of Sobel gradient, τ = @p quality_temperature bits),
	 * each normalised to sum 1, blended α · appearance + (1 − α) · quality.
	 * The paper blends the appearance similarity with a second measure
	 * without giving its form; the quality term is what makes the filter
	 * climb towards sharper, better exposed settings rather than only keep
	 * its appearance.
	 */
	static std::vector<double> blend_weights(const std::vector<double> &bc,
						 const std::vector<double> &entropy, double sigma,
						 double alpha, double quality_temperature);
	/** The same into @p out, its memory kept. */
	static void blend_weights(const std::vector<double> &bc, const std::vector<double> &entropy,
				  double sigma, double alpha, double quality_temperature,
				  std::vector<double> *out);

private:
	std::vector<Particle> particles_;
	std::vector<Particle> resampled_; /* resample()'s other buffer, swapped with particles_ */
	ParticleFilterParams params_;
	double e_max_ = 0.0;
	double f_max_ = 0.0;
	double mean_e_ = 0.0, mean_f_ = 0.0;
	double prev_mean_e_ = 0.0, prev_mean_f_ = 0.0;
	std::mt19937_64 rng_;
};

} /* namespace autoexposure */
