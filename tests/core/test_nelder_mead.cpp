/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "autoexposure/nelder_mead.h"

using namespace autoexposure;

namespace {

using Objective = std::function<double(const std::vector<double> &)>;

/* Ask-tell until the simplex is smaller than @p tolerance or @p budget runs out. */
int minimise(NelderMead &nm, const Objective &f, double tolerance, int budget)
{
	int n = 0;
	while (!nm.converged(tolerance) && n < budget) {
		nm.tell(f(nm.ask()));
		n++;
	}
	return n;
}

TEST(NelderMead, QuadraticBowl2D)
{
	const Objective bowl = [](const std::vector<double> &x) {
		return (x[0] - 1.5) * (x[0] - 1.5) + 3.0 * (x[1] + 0.5) * (x[1] + 0.5) + 2.0;
	};
	NelderMead nm;
	nm.start({-2.0, 3.0}, {0.5, 0.5}, NelderMeadOptions{});
	const int used = minimise(nm, bowl, 1e-7, 1000);
	EXPECT_LT(used, 400);
	EXPECT_NEAR(nm.best()[0], 1.5, 1e-6);
	EXPECT_NEAR(nm.best()[1], -0.5, 1e-6);
	EXPECT_NEAR(nm.best_value(), 2.0, 1e-10);
	EXPECT_EQ(nm.evaluations(), used);
}

TEST(NelderMead, Rosenbrock2D)
{
	const Objective rosenbrock = [](const std::vector<double> &x) {
		return 100.0 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1.0 - x[0], 2);
	};
	NelderMead nm;
	nm.start({-1.2, 1.0}, {0.1, 0.1}, NelderMeadOptions{});
	minimise(nm, rosenbrock, 1e-8, 5000);
	EXPECT_NEAR(nm.best()[0], 1.0, 1e-3);
	EXPECT_NEAR(nm.best()[1], 1.0, 2e-3);
	EXPECT_LT(nm.best_value(), 1e-6);
}

TEST(NelderMead, OneDimensionalParabola)
{
	NelderMead nm;
	nm.start({0.0}, 16.0, {0.5}, NelderMeadOptions{}); /* x0's value known: f(0) = 16 */
	EXPECT_EQ(nm.ask()[0], 0.5);
	minimise(nm, [](const std::vector<double> &x) { return (x[0] - 4.0) * (x[0] - 4.0); }, 1e-6,
		 200);
	EXPECT_NEAR(nm.best()[0], 4.0, 1e-5);
}

TEST(NelderMead, StaysInTheBoxAndFindsTheBoundOptimum)
{
	NelderMeadOptions o;
	o.lower = {-1.0, -1.0};
	o.upper = {1.0, 1.0};
	const Objective f = [](const std::vector<double> &x) {
		return (x[0] - 3.0) * (x[0] - 3.0) + (x[1] - 0.25) * (x[1] - 0.25);
	};
	NelderMead nm;
	nm.start({0.0, 0.0}, {0.3, 0.3}, o);
	for (int i = 0; i < 300 && !nm.converged(1e-7); i++) {
		const std::vector<double> x = nm.ask();
		ASSERT_GE(x[0], -1.0);
		ASSERT_LE(x[0], 1.0);
		ASSERT_GE(x[1], -1.0);
		ASSERT_LE(x[1], 1.0);
		nm.tell(f(x));
	}
	EXPECT_NEAR(nm.best()[0], 1.0, 1e-5);
	EXPECT_NEAR(nm.best()[1], 0.25, 1e-3);
}

TEST(NelderMead, StartStepTheBoxWouldCancelGoesTheOtherWay)
{
	NelderMeadOptions o;
	o.lower = {0.0};
	o.upper = {1.0};
	NelderMead nm;
	nm.start({1.0}, 5.0, {0.2}, o);
	EXPECT_NEAR(nm.ask()[0], 0.8, 1e-12);
}

TEST(NelderMead, StepsAreBoundedFromTheBestVertex)
{
	NelderMeadOptions o;
	o.max_step = {0.5};
	NelderMead nm;
	nm.start({0.0}, {0.4}, o);
	double best = 0.0;
	/* A far minimum: expansions would double the step each time. */
	for (int i = 0; i < 60; i++) {
		const double x = nm.ask()[0];
		ASSERT_LE(std::fabs(x - nm.best()[0]), 0.5 + 1e-12) << "evaluation " << i;
		nm.tell((x - 100.0) * (x - 100.0));
		best = nm.best()[0];
	}
	EXPECT_GT(best, 10.0);
}

TEST(NelderMead, NonFiniteValuesAreWorst)
{
	NelderMead nm;
	nm.start({0.0}, 1.0, {1.0}, NelderMeadOptions{});
	nm.tell(NAN); /* x = 1 */
	EXPECT_EQ(nm.best()[0], 0.0);
	EXPECT_TRUE(std::isfinite(nm.size()));
}

TEST(NelderMead, SizeIsInfiniteUntilTheSimplexIsEvaluated)
{
	NelderMead nm;
	EXPECT_FALSE(nm.running());
	nm.start({0.0, 0.0}, {1.0, 1.0}, NelderMeadOptions{});
	EXPECT_EQ(nm.phase(), NelderMead::Phase::Init);
	EXPECT_FALSE(nm.converged(1e9));
	nm.tell(1.0);
	nm.tell(2.0);
	EXPECT_FALSE(nm.converged(1e9));
	nm.tell(3.0);
	EXPECT_EQ(nm.phase(), NelderMead::Phase::Reflect);
	EXPECT_DOUBLE_EQ(nm.size(), 1.0);
	/* Reflection of the worst (0, 1) through the centroid (0.5, 0) of the others. */
	EXPECT_DOUBLE_EQ(nm.ask()[0], 1.0);
	EXPECT_DOUBLE_EQ(nm.ask()[1], -1.0);
}

} /* namespace */
