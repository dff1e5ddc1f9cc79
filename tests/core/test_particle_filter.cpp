/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * The particle filter's equations (Nguyen & Jeon eq. 5–9) pinned with
 * hand-computed values: the weight of eq. 6, BC of identical histograms,
 * the blend, the weighted mean of eq. 9, the velocities of eq. 8, the moves
 * of eq. 5 and resampling keeping N.
 */
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "autoexposure/metrics/sobel_entropy.h"
#include "autoexposure/particle_filter.h"

using namespace autoexposure;

namespace {

ParticleFilterParams params(int n, double se, double sf)
{
	ParticleFilterParams p;
	p.count = n;
	p.sigma_e = se;
	p.sigma_f = sf;
	return p;
}

double mean_of(const std::vector<double> &v)
{
	double s = 0.0;
	for (double x : v)
		s += x;
	return s / v.size();
}

double sd_of(const std::vector<double> &v)
{
	const double m = mean_of(v);
	double s = 0.0;
	for (double x : v)
		s += (x - m) * (x - m);
	return std::sqrt(s / v.size());
}

} /* namespace */

/* Eq. 6: exp(−(1 − 0.9)/(2 · 0.2²)) / (√(2π) · 0.2) = e^−1.25 / 0.501326 = 0.571494. */
TEST(ParticleFilter, Equation6HandComputed)
{
	EXPECT_NEAR(ParticleFilter::bhattacharyya_weight(0.9, 0.2), 0.5714943850267673, 1e-12);
	/* BC = 1 (identical histograms): the peak 1/(√(2π) σ) = 1.994711. */
	const std::vector<double> h{0.1, 0.6, 0.3};
	const double bc = bhattacharyya_coefficient(h, h);
	EXPECT_NEAR(bc, 1.0, 1e-15);
	EXPECT_NEAR(ParticleFilter::bhattacharyya_weight(bc, 0.2), 1.9947114020071635, 1e-12);
}

/*
 * Two particles, BC (1, 0.9), h (4, 3.9) bits, σ 0.2, α ½, τ 0.1:
 * appearance (1, e^−1.25)/(1 + e^−1.25) = (0.777299, 0.222701),
 * quality (1, e^−1)/(1 + e^−1) = (0.731059, 0.268941),
 * blended ½ each: (0.754179, 0.245821).
 */
TEST(ParticleFilter, BlendHandComputed)
{
	const std::vector<double> w =
		ParticleFilter::blend_weights({1.0, 0.9}, {4.0, 3.9}, 0.2, 0.5, 0.1);
	ASSERT_EQ(w.size(), 2u);
	EXPECT_NEAR(w[0], 0.754179219902348, 1e-12);
	EXPECT_NEAR(w[1], 0.24582078009765196, 1e-12);
	/* α = 1: appearance only; α = 0: quality only. */
	EXPECT_NEAR(ParticleFilter::blend_weights({1.0, 0.9}, {4.0, 3.9}, 0.2, 1.0, 0.1)[0],
		    1.0 / (1.0 + std::exp(-1.25)), 1e-12);
	EXPECT_NEAR(ParticleFilter::blend_weights({1.0, 0.9}, {4.0, 3.9}, 0.2, 0.0, 0.1)[1],
		    std::exp(-1.0) / (1.0 + std::exp(-1.0)), 1e-12);
}

/* Eq. 9 on three particles at e (2, 4, 10), f (1, 3, 5) with weights ½, ¼, ¼:
 * ē = 1 + 1 + 2.5 = 4.5, f̄ = 0.5 + 0.75 + 1.25 = 2.5. */
TEST(ParticleFilter, EstimateIsTheWeightedMean)
{
	ParticleFilter pf;
	pf.init(0, 0, 15, 14, params(3, 2.0, 1.0), 1);
	pf.particles()[0].e = 2;
	pf.particles()[0].f = 1;
	pf.particles()[1].e = 4;
	pf.particles()[1].f = 3;
	pf.particles()[2].e = 10;
	pf.particles()[2].f = 5;
	pf.set_weights({2.0, 1.0, 1.0}); /* normalised to ½, ¼, ¼ */
	EXPECT_DOUBLE_EQ(pf.particles()[0].weight, 0.5);
	double e = 0.0, f = 0.0;
	pf.estimate(&e, &f);
	EXPECT_DOUBLE_EQ(e, 4.5);
	EXPECT_DOUBLE_EQ(f, 2.5);
	EXPECT_EQ(pf.max_weight_index(), 0);
	/* All-zero weights fall back to uniform: (2 + 4 + 10)/3. */
	pf.set_weights({0.0, 0.0, 0.0});
	pf.estimate(&e, &f);
	EXPECT_DOUBLE_EQ(e, 16.0 / 3.0);
}

/*
 * Eq. 8: the estimate moves from (7, 6) to (9, 5): Δ = (2, −1), so
 * ė ~ N(2, (0.5 · 2)²) and ḟ ~ N(−1, 0.5²); with Δ = 0 all velocities are 0.
 */
TEST(ParticleFilter, VelocitiesFollowEquation8)
{
	ParticleFilter pf;
	pf.init(7, 6, 100, 100, params(20000, 2.0, 1.0), 42);
	for (Particle &p : pf.particles()) {
		p.e = 9;
		p.f = 5;
	}
	double e = 0.0, f = 0.0;
	pf.estimate(&e, &f);
	EXPECT_DOUBLE_EQ(pf.previous_mean_e(), 7.0);
	pf.update_velocities();
	std::vector<double> de, df;
	for (const Particle &p : pf.particles()) {
		de.push_back(p.de);
		df.push_back(p.df);
	}
	EXPECT_NEAR(mean_of(de), 2.0, 0.03);
	EXPECT_NEAR(sd_of(de), 1.0, 0.03);
	EXPECT_NEAR(mean_of(df), -1.0, 0.015);
	EXPECT_NEAR(sd_of(df), 0.5, 0.015);

	pf.estimate(&e, &f); /* no move this time */
	pf.update_velocities();
	for (const Particle &p : pf.particles()) {
		EXPECT_EQ(p.de, 0.0);
		EXPECT_EQ(p.df, 0.0);
	}
}

/* Eq. 5: x_k = x_{k−1} + ẋ_{k−1} + N(0, σ²), clamped to the grid. */
TEST(ParticleFilter, PredictFollowsEquation5)
{
	ParticleFilter pf;
	pf.init(50, 50, 101, 101, params(20000, 2.0, 1.0), 7);
	for (Particle &p : pf.particles()) {
		p.de = 3.0;
		p.df = -2.0;
	}
	pf.predict();
	std::vector<double> e, f;
	for (const Particle &p : pf.particles()) {
		e.push_back(p.e);
		f.push_back(p.f);
	}
	EXPECT_NEAR(mean_of(e), 53.0, 0.05);
	EXPECT_NEAR(sd_of(e), 2.0, 0.05);
	EXPECT_NEAR(mean_of(f), 48.0, 0.03);
	EXPECT_NEAR(sd_of(f), 1.0, 0.03);

	/* No noise: exactly position + velocity; past the grid's end: the end. */
	ParticleFilter exact;
	exact.init(3, 2, 15, 14, params(4, 0.0, 0.0), 1);
	exact.particles()[0].de = 1.5;
	exact.particles()[1].de = 40.0;
	exact.particles()[2].df = -5.0;
	exact.predict();
	EXPECT_DOUBLE_EQ(exact.particles()[0].e, 4.5);
	EXPECT_DOUBLE_EQ(exact.particles()[1].e, 14.0);
	EXPECT_DOUBLE_EQ(exact.particles()[2].f, 0.0);
	EXPECT_DOUBLE_EQ(exact.particles()[3].e, 3.0);
}

TEST(ParticleFilter, ResamplingKeepsN)
{
	ParticleFilter pf;
	pf.init(5, 5, 15, 14, params(40, 2.0, 1.0), 3);
	pf.predict();
	std::vector<double> w(40, 0.0);
	w[7] = 3.0;
	w[21] = 1.0;
	pf.set_weights(w);
	const Particle heavy = pf.particles()[7], light = pf.particles()[21];
	pf.resample();
	ASSERT_EQ(pf.particles().size(), 40u);
	int n_heavy = 0, n_light = 0;
	for (const Particle &p : pf.particles()) {
		EXPECT_DOUBLE_EQ(p.weight, 1.0 / 40.0);
		n_heavy += p.e == heavy.e && p.f == heavy.f;
		n_light += p.e == light.e && p.f == light.f;
	}
	/* Systematic resampling: N·w copies, ±1: 30 and 10. */
	EXPECT_EQ(n_heavy + n_light, 40);
	EXPECT_NEAR(n_heavy, 30, 1);
	/* A weight of 1 on one particle: all N become it. */
	std::vector<double> one(40, 0.0);
	one[0] = 1.0;
	pf.set_weights(one);
	const Particle first = pf.particles()[0];
	pf.resample();
	ASSERT_EQ(pf.particles().size(), 40u);
	for (const Particle &p : pf.particles())
		EXPECT_EQ(p.e, first.e);
}

TEST(ParticleFilter, SameSeedSameParticles)
{
	ParticleFilter a, b, c;
	a.init(7, 6, 15, 14, params(40, 2.0, 1.0), 11);
	b.init(7, 6, 15, 14, params(40, 2.0, 1.0), 11);
	c.init(7, 6, 15, 14, params(40, 2.0, 1.0), 12);
	a.predict();
	b.predict();
	c.predict();
	bool differs = false;
	for (std::size_t i = 0; i < 40; i++) {
		EXPECT_EQ(a.particles()[i].e, b.particles()[i].e);
		EXPECT_EQ(a.particles()[i].f, b.particles()[i].f);
		differs |= a.particles()[i].e != c.particles()[i].e;
	}
	EXPECT_TRUE(differs);
}
