/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/particle_filter.h"

#include <algorithm>
#include <cmath>

namespace autoexposure {

void ParticleFilter::init(double e, double f, int exposure_levels, int focus_levels,
			  const ParticleFilterParams &params, std::uint64_t seed)
{
	params_ = params;
	params_.count = std::max(1, params.count);
	e_max_ = std::max(0, exposure_levels - 1);
	f_max_ = std::max(0, focus_levels - 1);
	rng_.seed(seed);
	Particle p;
	p.e = std::clamp(e, 0.0, e_max_);
	p.f = std::clamp(f, 0.0, f_max_);
	p.weight = 1.0 / params_.count;
	particles_.assign(static_cast<std::size_t>(params_.count), p);
	mean_e_ = prev_mean_e_ = p.e;
	mean_f_ = prev_mean_f_ = p.f;
}

void ParticleFilter::predict()
{
	std::normal_distribution<double> unit(0.0, 1.0);
	for (Particle &p : particles_) {
		/* Both draws always, so an axis of one level keeps the stream aligned. */
		const double ue = params_.sigma_e * unit(rng_);
		const double uf = params_.sigma_f * unit(rng_);
		p.e = std::clamp(p.e + p.de + ue, 0.0, e_max_);
		p.f = std::clamp(p.f + p.df + uf, 0.0, f_max_);
	}
}

void ParticleFilter::set_weights(const std::vector<double> &weights)
{
	double sum = 0.0;
	for (std::size_t i = 0; i < particles_.size(); i++) {
		const double w = i < weights.size() && weights[i] > 0.0 && std::isfinite(weights[i])
			? weights[i] : 0.0;
		particles_[i].weight = w;
		sum += w;
	}
	for (Particle &p : particles_)
		p.weight = sum > 0.0 ? p.weight / sum : 1.0 / particles_.size();
}

void ParticleFilter::estimate(double *e, double *f)
{
	double se = 0.0, sf = 0.0;
	for (const Particle &p : particles_) {
		se += p.weight * p.e;
		sf += p.weight * p.f;
	}
	prev_mean_e_ = mean_e_;
	prev_mean_f_ = mean_f_;
	mean_e_ = se;
	mean_f_ = sf;
	if (e)
		*e = se;
	if (f)
		*f = sf;
}

void ParticleFilter::update_velocities()
{
	std::normal_distribution<double> unit(0.0, 1.0);
	const double d_e = mean_e_ - prev_mean_e_;
	const double d_f = mean_f_ - prev_mean_f_;
	for (Particle &p : particles_) {
		p.de = d_e + params_.velocity_jitter * d_e * unit(rng_);
		p.df = d_f + params_.velocity_jitter * d_f * unit(rng_);
	}
}

void ParticleFilter::resample()
{
	const std::size_t n = particles_.size();
	if (n == 0)
		return;
	/* Systematic: one uniform offset, N evenly spaced pointers into the CDF. */
	std::uniform_real_distribution<double> uniform(0.0, 1.0 / n);
	const double u0 = uniform(rng_);
	std::vector<Particle> &out = resampled_;
	out.clear();
	double cdf = particles_[0].weight;
	std::size_t i = 0;
	for (std::size_t j = 0; j < n; j++) {
		const double u = u0 + static_cast<double>(j) / n;
		while (u > cdf && i + 1 < n)
			cdf += particles_[++i].weight;
		out.push_back(particles_[i]);
		out.back().weight = 1.0 / n;
	}
	particles_.swap(out);
}

int ParticleFilter::max_weight_index() const
{
	int best = 0;
	for (std::size_t i = 1; i < particles_.size(); i++)
		if (particles_[i].weight > particles_[static_cast<std::size_t>(best)].weight)
			best = static_cast<int>(i);
	return best;
}

double ParticleFilter::bhattacharyya_weight(double bc, double sigma)
{
	constexpr double kSqrt2Pi = 2.5066282746310002;
	return std::exp(-(1.0 - bc) / (2.0 * sigma * sigma)) / (kSqrt2Pi * sigma);
}

std::vector<double> ParticleFilter::blend_weights(const std::vector<double> &bc,
						  const std::vector<double> &entropy, double sigma,
						  double alpha, double quality_temperature)
{
	std::vector<double> out;
	blend_weights(bc, entropy, sigma, alpha, quality_temperature, &out);
	return out;
}

void ParticleFilter::blend_weights(const std::vector<double> &bc,
				   const std::vector<double> &entropy, double sigma, double alpha,
				   double quality_temperature, std::vector<double> *weights)
{
	const std::size_t n = std::min(bc.size(), entropy.size());
	std::vector<double> &out = *weights;
	out.resize(n);
	double h_max = -HUGE_VAL;
	for (std::size_t i = 0; i < n; i++)
		h_max = std::max(h_max, entropy[i]);
	/* Two passes over the same terms, no arrays: the sums first, then each share. */
	auto appearance = [&](std::size_t i) { return bhattacharyya_weight(bc[i], sigma); };
	auto quality = [&](std::size_t i) {
		return std::exp(-(h_max - entropy[i]) / quality_temperature);
	};
	double sa = 0.0, sq = 0.0;
	for (std::size_t i = 0; i < n; i++) {
		sa += appearance(i);
		sq += quality(i);
	}
	for (std::size_t i = 0; i < n; i++)
		out[i] = alpha * (sa > 0.0 ? appearance(i) / sa : 0.0) +
			 (1.0 - alpha) * (sq > 0.0 ? quality(i) / sq : 0.0);
}

} /* namespace autoexposure */
