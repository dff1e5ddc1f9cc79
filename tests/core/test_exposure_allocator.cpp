/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * ExposureAllocator and ExposureLimits: shutter first, then gain; gain
 * first on the way down; flicker quantisation; limit checks.
 */
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "autoexposure/exposure_allocator.h"

using namespace autoexposure;

namespace {

/* 20·log10(2) = 6.020600 dB. */
const double kDb2 = 20.0 * std::log10(2.0);

/* Shutter 10 … 20000 µs, gain 0 … 24 dB, no flicker. */
ExposureLimits limits_20ms()
{
	ExposureLimits l;
	l.exposure_min_us = 10.0;
	l.exposure_max_us = 20000.0;
	l.gain_min_db = 0.0;
	l.gain_max_db = 24.0;
	l.focus_min = 0.0;
	l.focus_max = 1.0;
	l.flicker_period_us = 0.0;
	return l;
}

} /* namespace */

TEST(ExposureSettings, DecibelConversions)
{
	/* 6.0206 dB is a factor 2 (20·log10 2); 20 dB is 10; 0 dB is 1. */
	EXPECT_NEAR(db_to_linear(6.0206), 2.0, 1e-5);
	EXPECT_NEAR(linear_to_db(2.0), 6.0206, 1e-4);
	EXPECT_NEAR(db_to_linear(20.0), 10.0, 1e-12);
	EXPECT_NEAR(linear_to_db(10.0), 20.0, 1e-12);
	EXPECT_NEAR(db_to_linear(-20.0), 0.1, 1e-12);
	EXPECT_DOUBLE_EQ(db_to_linear(0.0), 1.0);
	EXPECT_DOUBLE_EQ(linear_to_db(1.0), 0.0);
	EXPECT_NEAR(linear_to_db(db_to_linear(13.7)), 13.7, 1e-12);

	/* EV = 10000 µs · 2 = 20000 µs. */
	EXPECT_NEAR(exposure_value_us(ExposureSettings{10000.0, kDb2, 0.0}), 20000.0, 1e-9);
	EXPECT_DOUBLE_EQ(exposure_value_us(ExposureSettings{1234.0, 0.0, 0.5}), 1234.0);
}

TEST(ExposureAllocator, RangeOfExposureValues)
{
	/* min 10 µs · 10^(0/20) = 10; max 20000 · 10^(24/20) = 20000 · 15.848932 = 316978.6. */
	const ExposureAllocator a(limits_20ms());
	EXPECT_DOUBLE_EQ(a.min_exposure_value_us(), 10.0);
	EXPECT_NEAR(a.max_exposure_value_us(), 316978.6, 0.1);

	/* With 6.0206 dB minimum gain the smallest EV doubles: 20 µs. */
	ExposureLimits l = limits_20ms();
	l.gain_min_db = kDb2;
	EXPECT_NEAR(ExposureAllocator(l).min_exposure_value_us(), 20.0, 1e-9);
}

TEST(ExposureAllocator, ShutterFirstThenGain)
{
	const ExposureAllocator a(limits_20ms());

	/* Below the shutter limit all of it is shutter. */
	ExposureSettings s = a.split(5000.0, 0.0);
	EXPECT_DOUBLE_EQ(s.exposure_us, 5000.0);
	EXPECT_DOUBLE_EQ(s.gain_db, 0.0);

	/* Exactly at exposure_max · gain_min = 20000 µs: shutter full, no gain. */
	s = a.split(20000.0, 0.0);
	EXPECT_DOUBLE_EQ(s.exposure_us, 20000.0);
	EXPECT_NEAR(s.gain_db, 0.0, 1e-12);

	/* 40000 µs: shutter stays at 20000, gain makes the factor 2 = 6.0206 dB. */
	s = a.split(40000.0, 0.0);
	EXPECT_DOUBLE_EQ(s.exposure_us, 20000.0);
	EXPECT_NEAR(s.gain_db, kDb2, 1e-9);

	/* 200000 µs: factor 10 → 20 dB. */
	s = a.split(200000.0, 0.0);
	EXPECT_DOUBLE_EQ(s.exposure_us, 20000.0);
	EXPECT_NEAR(s.gain_db, 20.0, 1e-9);
}

TEST(ExposureAllocator, GainComesDownFirst)
{
	/*
	 * Minimum gain 6.0206 dB (×2): the shutter is full from EV =
	 * 20000 · 2 = 40000 µs up. Walking the EV down from the top, the gain
	 * falls while the shutter stays full, and once the EV is below 40000 the
	 * gain sits at its minimum and only the shutter moves.
	 */
	ExposureLimits l = limits_20ms();
	l.gain_min_db = kDb2;
	const ExposureAllocator a(l);

	/* 160000 µs: 20000 µs · 8 → gain 3 · 6.0206 = 18.0618 dB. */
	ExposureSettings s = a.split(160000.0, 0.0);
	EXPECT_DOUBLE_EQ(s.exposure_us, 20000.0);
	EXPECT_NEAR(s.gain_db, 3.0 * kDb2, 1e-9);

	/* 80000 µs: 20000 · 4 → 12.0412 dB. */
	s = a.split(80000.0, 0.0);
	EXPECT_DOUBLE_EQ(s.exposure_us, 20000.0);
	EXPECT_NEAR(s.gain_db, 2.0 * kDb2, 1e-9);

	/* The knee, 40000 µs: full shutter at minimum gain. */
	s = a.split(40000.0, 0.0);
	EXPECT_NEAR(s.exposure_us, 20000.0, 1e-9);
	EXPECT_NEAR(s.gain_db, kDb2, 1e-9);

	/* 30000 µs: gain at its minimum, shutter 30000 / 2 = 15000 µs. */
	s = a.split(30000.0, 0.0);
	EXPECT_NEAR(s.exposure_us, 15000.0, 1e-9);
	EXPECT_NEAR(s.gain_db, kDb2, 1e-9);

	/* 1000 µs: shutter 500 µs, gain still at the minimum. */
	s = a.split(1000.0, 0.0);
	EXPECT_NEAR(s.exposure_us, 500.0, 1e-9);
	EXPECT_NEAR(s.gain_db, kDb2, 1e-9);

	/* The whole way down, every split's EV is the one asked for, and the
	 * gain is above its minimum only where the shutter is at its maximum. */
	for (double ev = 300000.0; ev > 25.0; ev *= 0.9) {
		s = a.split(ev, 0.0);
		EXPECT_NEAR(exposure_value_us(s), ev, ev * 1e-12) << ev;
		if (s.gain_db > l.gain_min_db + 1e-9) {
			EXPECT_DOUBLE_EQ(s.exposure_us, l.exposure_max_us) << ev;
		}
		if (ev < 40000.0) {
			EXPECT_NEAR(s.gain_db, l.gain_min_db, 1e-9) << ev;
		}
	}
}

TEST(ExposureAllocator, BoundariesAndBeyond)
{
	const ExposureAllocator a(limits_20ms());
	const double max_ev = 20000.0 * db_to_linear(24.0);

	/* Exactly the largest EV: both at their maximum. */
	ExposureSettings s = a.split(max_ev, 0.0);
	EXPECT_DOUBLE_EQ(s.exposure_us, 20000.0);
	EXPECT_NEAR(s.gain_db, 24.0, 1e-9);

	/* Beyond it: clamped to both maxima. */
	s = a.split(max_ev * 10.0, 0.0);
	EXPECT_DOUBLE_EQ(s.exposure_us, 20000.0);
	EXPECT_DOUBLE_EQ(s.gain_db, 24.0);
	s = a.split(std::numeric_limits<double>::infinity(), 0.0);
	EXPECT_DOUBLE_EQ(s.exposure_us, 20000.0);
	EXPECT_DOUBLE_EQ(s.gain_db, 24.0);

	/* Exactly the smallest (10 µs at 0 dB) and below it: both at their minimum. */
	s = a.split(10.0, 0.0);
	EXPECT_DOUBLE_EQ(s.exposure_us, 10.0);
	EXPECT_DOUBLE_EQ(s.gain_db, 0.0);
	s = a.split(1.0, 0.0);
	EXPECT_DOUBLE_EQ(s.exposure_us, 10.0);
	EXPECT_DOUBLE_EQ(s.gain_db, 0.0);
	s = a.split(0.0, 0.0);
	EXPECT_DOUBLE_EQ(s.exposure_us, 10.0);
	EXPECT_DOUBLE_EQ(s.gain_db, 0.0);

	/* Below the minimum with a raised minimum gain (3 dB): 10 µs, 3 dB. */
	ExposureLimits l = limits_20ms();
	l.gain_min_db = 3.0;
	s = ExposureAllocator(l).split(1.0, 0.0);
	EXPECT_NEAR(s.exposure_us, 10.0, 1e-9);
	EXPECT_NEAR(s.gain_db, 3.0, 1e-9);
}

TEST(ExposureAllocator, FlickerQuantisesLongShutters)
{
	/* 100 Hz flicker: period 10000 µs; shutter up to 40000 µs. */
	ExposureLimits l = limits_20ms();
	l.exposure_max_us = 40000.0;
	l.flicker_period_us = 10000.0;
	const ExposureAllocator a(l);

	/* 25000 µs → 2 whole periods = 20000 µs, gain 20·log10(25000/20000)
	 * = 20·log10(1.25) = 1.938200 dB. */
	ExposureSettings s = a.split(25000.0, 0.0);
	EXPECT_DOUBLE_EQ(s.exposure_us, 20000.0);
	EXPECT_NEAR(s.gain_db, 20.0 * std::log10(1.25), 1e-9);
	EXPECT_NEAR(s.gain_db, 1.9382, 1e-4);

	/* 39999 µs → 3 periods, gain 20·log10(1.3333). */
	s = a.split(39999.0, 0.0);
	EXPECT_DOUBLE_EQ(s.exposure_us, 30000.0);
	EXPECT_NEAR(s.gain_db, 20.0 * std::log10(39999.0 / 30000.0), 1e-9);

	/* Whole periods stay as they are. */
	s = a.split(30000.0, 0.0);
	EXPECT_DOUBLE_EQ(s.exposure_us, 30000.0);
	EXPECT_NEAR(s.gain_db, 0.0, 1e-12);

	/* Up to one period the shutter is not quantised. */
	s = a.split(5000.0, 0.0);
	EXPECT_DOUBLE_EQ(s.exposure_us, 5000.0);
	EXPECT_DOUBLE_EQ(s.gain_db, 0.0);
	s = a.split(9999.5, 0.0);
	EXPECT_DOUBLE_EQ(s.exposure_us, 9999.5);
	EXPECT_DOUBLE_EQ(s.gain_db, 0.0);
	s = a.split(10000.0, 0.0);
	EXPECT_DOUBLE_EQ(s.exposure_us, 10000.0);
	EXPECT_DOUBLE_EQ(s.gain_db, 0.0);

	/* Without flicker the same 25000 µs is all shutter. */
	l.flicker_period_us = 0.0;
	s = ExposureAllocator(l).split(25000.0, 0.0);
	EXPECT_DOUBLE_EQ(s.exposure_us, 25000.0);
	EXPECT_DOUBLE_EQ(s.gain_db, 0.0);
}

TEST(ExposureAllocator, FocusIsClamped)
{
	ExposureLimits l = limits_20ms();
	l.focus_min = 0.2;
	l.focus_max = 0.8;
	const ExposureAllocator a(l);
	EXPECT_DOUBLE_EQ(a.split(1000.0, 0.5).focus, 0.5);
	EXPECT_DOUBLE_EQ(a.split(1000.0, 1.5).focus, 0.8);
	EXPECT_DOUBLE_EQ(a.split(1000.0, -0.5).focus, 0.2);
	EXPECT_DOUBLE_EQ(a.split(1000.0, 0.2).focus, 0.2);
}

TEST(ExposureLimits, ValidRejectsBadBounds)
{
	const double nan = std::numeric_limits<double>::quiet_NaN();
	const double inf = std::numeric_limits<double>::infinity();
	std::string error;

	EXPECT_TRUE(ExposureLimits{}.valid(&error)) << error;
	EXPECT_TRUE(limits_20ms().valid(&error)) << error;

	/* min == max is a fixed setting, allowed. */
	ExposureLimits l = limits_20ms();
	l.exposure_min_us = l.exposure_max_us = 5000.0;
	l.gain_min_db = l.gain_max_db = 6.0;
	EXPECT_TRUE(l.valid(&error)) << error;

	auto expect_invalid = [](const ExposureLimits &bad, const char *mentions) {
		std::string why;
		EXPECT_FALSE(bad.valid(&why)) << mentions;
		EXPECT_NE(why.find(mentions), std::string::npos) << "\"" << why << "\"";
		EXPECT_FALSE(bad.valid()); /* no error string wanted */
	};

	l = limits_20ms();
	l.exposure_min_us = 30000.0; /* above the maximum 20000 */
	expect_invalid(l, "exposure");
	l = limits_20ms();
	l.gain_min_db = 30.0;
	expect_invalid(l, "gain");
	l = limits_20ms();
	l.focus_min = 2.0;
	expect_invalid(l, "focus");
	l = limits_20ms();
	l.exposure_max_us = nan;
	expect_invalid(l, "finite");
	l = limits_20ms();
	l.gain_max_db = inf;
	expect_invalid(l, "finite");
	l = limits_20ms();
	l.focus_min = -inf;
	expect_invalid(l, "finite");
	l = limits_20ms();
	l.exposure_min_us = 0.0;
	expect_invalid(l, "exposure minimum");
	l = limits_20ms();
	l.exposure_min_us = -10.0;
	expect_invalid(l, "exposure minimum");
	l = limits_20ms();
	l.flicker_period_us = -10000.0;
	expect_invalid(l, "flicker");
	l = limits_20ms();
	l.flicker_period_us = nan;
	expect_invalid(l, "flicker");
}

TEST(ExposureLimits, IntersectTakesTheTighterBound)
{
	ExposureLimits a = limits_20ms(); /* 10 … 20000 µs, 0 … 24 dB, focus 0 … 1 */
	ExposureLimits b;
	b.exposure_min_us = 100.0;
	b.exposure_max_us = 1.0e6;
	b.gain_min_db = 3.0;
	b.gain_max_db = 30.0;
	b.focus_min = 0.2;
	b.focus_max = 2.0;
	b.flicker_period_us = 10000.0;

	for (const ExposureLimits &r : {a.intersect(b), b.intersect(a)}) {
		EXPECT_DOUBLE_EQ(r.exposure_min_us, 100.0);
		EXPECT_DOUBLE_EQ(r.exposure_max_us, 20000.0);
		EXPECT_DOUBLE_EQ(r.gain_min_db, 3.0);
		EXPECT_DOUBLE_EQ(r.gain_max_db, 24.0);
		EXPECT_DOUBLE_EQ(r.focus_min, 0.2);
		EXPECT_DOUBLE_EQ(r.focus_max, 1.0);
		EXPECT_DOUBLE_EQ(r.flicker_period_us, 10000.0);
		EXPECT_TRUE(r.valid());
	}
}

TEST(ExposureLimits, ClampEachAxis)
{
	const ExposureLimits l = limits_20ms();
	ExposureSettings s = l.clamp(ExposureSettings{50000.0, -3.0, 1.5});
	EXPECT_DOUBLE_EQ(s.exposure_us, 20000.0);
	EXPECT_DOUBLE_EQ(s.gain_db, 0.0);
	EXPECT_DOUBLE_EQ(s.focus, 1.0);
	s = l.clamp(ExposureSettings{1.0, 30.0, -1.0});
	EXPECT_DOUBLE_EQ(s.exposure_us, 10.0);
	EXPECT_DOUBLE_EQ(s.gain_db, 24.0);
	EXPECT_DOUBLE_EQ(s.focus, 0.0);
	const ExposureSettings inside{1234.0, 5.0, 0.5};
	EXPECT_EQ(l.clamp(inside), inside);
}
