/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * The sweep's and the particle filter's grid of exposure × focus levels,
 * the probe round and the request log.
 */
#include <gtest/gtest.h>

#include <cmath>

#include "autoexposure/probe_schedule.h"
#include "autoexposure/setting_grid.h"
#include "autoexposure/sweep_controller.h"

using namespace autoexposure;

namespace {

ExposureLimits limits()
{
	ExposureLimits l;
	l.exposure_min_us = 100.0;
	l.exposure_max_us = 10000.0;
	l.gain_min_db = 0.0;
	l.gain_max_db = 20.0; /* ×10: exposure values 100 .. 100000 µs */
	l.focus_min = 0.0;
	l.focus_max = 1.0;
	return l;
}

} /* namespace */

/* 4 exposure levels over 100 .. 100000 µs: ×10 each (100, 1000, 10000,
 * 100000); 5 focus levels over 0..1: 0, 0.25, 0.5, 0.75, 1. */
TEST(SettingGrid, LevelsHandComputed)
{
	SettingGrid g;
	g.configure(limits(), 4, 5);
	ASSERT_EQ(g.size(), 20);
	EXPECT_NEAR(g.exposure_value_us(0), 100.0, 1e-9);
	EXPECT_NEAR(g.exposure_value_us(1), 1000.0, 1e-9);
	EXPECT_NEAR(g.exposure_value_us(3), 100000.0, 1e-6);
	EXPECT_NEAR(g.exposure_value_us(0.5), std::sqrt(10.0) * 100.0, 1e-9);
	EXPECT_DOUBLE_EQ(g.focus(2), 0.5);
	EXPECT_DOUBLE_EQ(g.focus(4), 1.0);
	/* The allocator: shutter first, gain only past 10000 µs. */
	const ExposureSettings s2 = g.settings(2, 1);
	EXPECT_NEAR(s2.exposure_us, 10000.0, 1e-6);
	EXPECT_NEAR(s2.gain_db, 0.0, 1e-9);
	EXPECT_DOUBLE_EQ(s2.focus, 0.25);
	const ExposureSettings s3 = g.settings(3, 0);
	EXPECT_NEAR(s3.exposure_us, 10000.0, 1e-6);
	EXPECT_NEAR(s3.gain_db, 20.0, 1e-9);
}

TEST(SettingGrid, CellOfRoundTripsAndRefusesOffGrid)
{
	SettingGrid g;
	g.configure(limits(), 15, 14);
	for (int c = 0; c < g.size(); c++)
		EXPECT_EQ(g.cell_of(g.cell_settings(c)), c);
	/* Half a level away: no cell. */
	EXPECT_EQ(g.cell_of(g.settings(3.5, 2)), -1);
	EXPECT_EQ(g.cell_of(g.settings(3, 2.5)), -1);
	ExposureSettings bad;
	bad.exposure_us = 0.0;
	EXPECT_EQ(g.cell_of(bad), -1);
	double e = 0.0, f = 0.0;
	g.levels_of(g.settings(3.25, 7.5), &e, &f);
	EXPECT_NEAR(e, 3.25, 1e-9);
	EXPECT_NEAR(f, 7.5, 1e-9);
}

TEST(SettingGrid, EqualLimitsGiveOneLevel)
{
	ExposureLimits l = limits();
	l.focus_min = l.focus_max = 0.3;
	SettingGrid g;
	g.configure(l, 15, 14);
	EXPECT_EQ(g.focus_levels(), 1);
	EXPECT_EQ(g.size(), 15);
	EXPECT_DOUBLE_EQ(g.focus(5), 0.3);
	l.exposure_min_us = l.exposure_max_us = 500.0;
	l.gain_min_db = l.gain_max_db = 0.0;
	g.configure(l, 15, 14);
	EXPECT_EQ(g.size(), 1);
	EXPECT_EQ(g.cell_of(g.cell_settings(0)), 0);
}

TEST(SettingGrid, FullScanIsASnakeOverEveryCell)
{
	SettingGrid g;
	g.configure(limits(), 3, 2);
	const std::vector<int> cells = full_scan_cells(g);
	/* Focus 0: exposure 0,1,2; focus 1: exposure 2,1,0. */
	const std::vector<int> want{0, 1, 2, 5, 4, 3};
	EXPECT_EQ(cells, want);
}

TEST(ProbeSchedule, DistinctCellsOneRequestEachThenRetries)
{
	ProbeSchedule p;
	p.start({4, 2, 4, 9, 2}, 3, 1);
	ASSERT_EQ(p.cells().size(), 3u); /* 4, 2, 9 */
	EXPECT_FALSE(p.done());
	EXPECT_EQ(p.next(10), 4);
	EXPECT_EQ(p.next(11), 2);
	CellMeasure m;
	m.entropy = 2.0;
	EXPECT_TRUE(p.offer(9, m)); /* seen before its request: not asked */
	EXPECT_FALSE(p.offer(9, m)); /* measured once only */
	EXPECT_FALSE(p.offer(5, m)); /* not in the round */
	EXPECT_EQ(p.next(12), -1);   /* all asked: wait */
	EXPECT_TRUE(p.offer(4, m));
	EXPECT_EQ(p.next(14), -1);   /* 2 asked at 11, timeout 3 */
	EXPECT_EQ(p.next(15), 2);    /* asked again */
	EXPECT_EQ(p.next(19), -1);   /* retries used: given up */
	EXPECT_TRUE(p.done());
	EXPECT_EQ(p.measure(2), nullptr);
	ASSERT_NE(p.measure(4), nullptr);
	EXPECT_EQ(p.requests(), 3);
}

TEST(RequestLog, TheLatestMatchingRequestDecides)
{
	RequestLog log;
	ExposureSettings a, b;
	a.exposure_us = 1000.0;
	b.exposure_us = 2000.0;
	b.focus = 0.5;
	log.push(1, a, true);
	log.push(2, b, false);
	EXPECT_TRUE(log.probe_at(a, 4, 0.01));
	EXPECT_FALSE(log.probe_at(b, 4, 0.01));
	log.push(3, a, false);
	EXPECT_FALSE(log.probe_at(a, 5, 0.01));
	ExposureSettings c = b;
	c.focus = 0.6;
	EXPECT_FALSE(log.probe_at(c, 5, 0.01)); /* matches nothing */
}
