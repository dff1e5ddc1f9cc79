/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * SettingLatency: the frame a simulated camera's setting lands on, late at
 * random (jitter) or never (a dropped write).
 */
#include <cstdint>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "autoexposure/delayed_settings.h"
#include "autoexposure/sim/setting_latency.h"
#include "../core/print_settings.h"

using autoexposure::DelayedSettings;
using autoexposure::ExposureSettings;
using autoexposure::sim::LatencyModel;
using autoexposure::sim::SettingLatency;

namespace {

/* Settings told apart by their shutter time; gain and focus ride along. */
ExposureSettings S(double exposure_us)
{
	return ExposureSettings{ exposure_us, exposure_us / 1000.0, 0.25 };
}

LatencyModel model(unsigned delay_frames, double jitter = 0.0, double write_drop = 0.0,
		   std::uint32_t seed = 1)
{
	return LatencyModel{ delay_frames, jitter, write_drop, seed };
}

/* Either class takes the write made after frame @p after_frame. */
void write(SettingLatency &latency, std::uint64_t after_frame, const ExposureSettings &s)
{
	latency.write(after_frame, s);
}

void write(DelayedSettings &delayed, std::uint64_t after_frame, const ExposureSettings &s)
{
	delayed.push(after_frame, s);
}

/*
 * hdrsimsrc's loop: frame 0 is taken with request_us[0], and request_us[n]
 * is written before frame n (after frame n - 1). The shutter of every frame,
 * from SettingLatency or from the DelayedSettings hdrsimsrc used before.
 */
template<typename Latency>
std::vector<double> run(Latency &latency, const std::vector<double> &request_us)
{
	std::vector<double> taken_us;
	latency.reset(S(request_us[0]));
	for (std::size_t n = 0; n < request_us.size(); n++) {
		if (n > 0)
			write(latency, n - 1, S(request_us[n]));
		taken_us.push_back(latency.in_effect(n).exposure_us);
	}
	return taken_us;
}

/* Requests from a few values, so that many repeat the previous one. */
std::vector<double> random_requests(std::size_t frames, unsigned seed)
{
	std::mt19937 rng(seed);
	std::vector<double> request_us;
	for (std::size_t n = 0; n < frames; n++)
		request_us.push_back(100.0 * (1 + rng() % 5));
	return request_us;
}

/* What happened to each new write: dropped, or landed a frame late. */
struct Outcome {
	std::vector<bool> dropped, late;
};

/*
 * @p writes distinct values, each written before a frame and then written
 * @p unchanged_writes times more, one per frame: a value not in effect on
 * its own frame but in effect on the next was late. Delay 1.
 */
Outcome observe(const LatencyModel &m, int writes, int unchanged_writes = 0)
{
	SettingLatency latency(m);
	Outcome o;
	latency.reset(S(1.0));
	std::uint64_t frame = 0;
	latency.in_effect(frame);
	for (int k = 0; k < writes; k++) {
		const ExposureSettings v = S(2.0 + k);
		const bool accepted = latency.write(frame, v);
		const bool on_time = latency.in_effect(++frame) == v;
		/* A frame later the write has landed, late or not. */
		for (int r = 0; r < unchanged_writes; r++) {
			EXPECT_TRUE(latency.write(frame, v)) << "an unchanged write is no new write";
			latency.in_effect(++frame);
		}
		const bool landed = latency.in_effect(++frame) == v;
		EXPECT_EQ(landed, accepted) << "write " << k;
		o.dropped.push_back(!accepted);
		o.late.push_back(accepted && !on_time);
	}
	return o;
}

} /* namespace */

TEST(SettingLatency, DelayOneIsTheNextFrame)
{
	SettingLatency latency(model(1));
	const std::vector<double> request_us = { 100, 200, 200, 300, 400, 400, 100, 100 };
	EXPECT_EQ(run(latency, request_us), request_us);
}

TEST(SettingLatency, DelayThreeHandComputed)
{
	/* Written before frames 1, 2 and 4 (after 0, 1, 3): in effect from 3, 4 and 6;
	 * the write before frame 3 repeats 300 and changes nothing. */
	SettingLatency latency(model(3));
	const std::vector<double> request_us = { 100, 200, 300, 300, 400, 400, 400, 400, 400 };
	const std::vector<double> expected_us = { 100, 100, 100, 200, 300, 300, 400, 400, 400 };
	EXPECT_EQ(run(latency, request_us), expected_us);
}

TEST(SettingLatency, FramesBeforeAnyWriteGetTheInitialSettings)
{
	SettingLatency latency(model(2));
	latency.reset(S(100));
	for (std::uint64_t f : { 0u, 1u, 5u, 1000u })
		EXPECT_EQ(latency.in_effect(f), S(100)) << f;
}

TEST(SettingLatency, WithoutJitterOrDropItIsDelayedSettings)
{
	for (unsigned delay : { 1u, 2u, 3u, 5u }) {
		const std::vector<double> request_us = random_requests(2000, delay);
		SettingLatency latency(model(delay, 0.0, 0.0, 99));
		DelayedSettings delayed(delay);
		EXPECT_EQ(run(latency, request_us), run(delayed, request_us)) << "delay " << delay;
	}
}

TEST(SettingLatency, FullJitterIsExactlyOneFrameLater)
{
	for (unsigned delay : { 1u, 3u }) {
		const std::vector<double> request_us = random_requests(2000, 10 + delay);
		SettingLatency latency(model(delay, 1.0));
		DelayedSettings one_more(delay + 1);
		EXPECT_EQ(run(latency, request_us), run(one_more, request_us)) << "delay " << delay;
	}
}

TEST(SettingLatency, FullDropNeverChanges)
{
	SettingLatency latency(model(1, 0.0, 1.0));
	latency.reset(S(100));
	for (std::uint64_t n = 1; n < 200; n++) {
		EXPECT_FALSE(latency.write(n - 1, S(100.0 + n))) << "a changed write is dropped";
		EXPECT_EQ(latency.in_effect(n), S(100)) << "frame " << n;
	}
}

TEST(SettingLatency, TheNewestLandedWriteWins)
{
	/* 200 is written with delay 3 and lands on frame 3; 300, written later
	 * with delay 1, lands first and is not undone by the older 200. */
	SettingLatency latency(model(3));
	latency.reset(S(100));
	latency.write(0, S(200));
	latency.set_model(model(1));
	EXPECT_EQ(latency.model().delay_frames, 1u);
	latency.write(0, S(300));
	const double expected_us[] = { 100, 300, 300, 300, 300 };
	for (std::uint64_t f = 0; f < 5; f++)
		EXPECT_EQ(latency.in_effect(f), S(expected_us[f])) << "frame " << f;
}

TEST(SettingLatency, SetModelKeepsWhatIsInFlight)
{
	/* 200, written with delay 2 after frame 0, still lands on frame 2 after
	 * the delay becomes 4. */
	SettingLatency latency(model(2));
	latency.reset(S(100));
	latency.write(0, S(200));
	EXPECT_EQ(latency.in_effect(1), S(100));
	latency.set_model(model(4));
	latency.write(1, S(300));
	const double expected_us[] = { 100, 100, 200, 200, 200, 300 };
	for (std::uint64_t f = 2; f < 6; f++)
		EXPECT_EQ(latency.in_effect(f), S(expected_us[f])) << "frame " << f;
}

TEST(SettingLatency, JitterAndDropFrequencies)
{
	const int writes = 10000;
	const Outcome o = observe(model(1, 0.2, 0.1, 5), writes);
	int dropped = 0, late = 0;
	for (int k = 0; k < writes; k++) {
		dropped += o.dropped[k];
		late += o.late[k];
	}
	/* About 5 binomial standard deviations: 30 drops, 0.004 of the late share. */
	EXPECT_NEAR(dropped, 1000, 150);
	EXPECT_NEAR(late / double(writes - dropped), 0.2, 0.02);
}

TEST(SettingLatency, DrawsAreDeterministicPerSeed)
{
	const Outcome a = observe(model(1, 0.2, 0.1, 5), 2000);
	const Outcome b = observe(model(1, 0.2, 0.1, 5), 2000);
	const Outcome c = observe(model(1, 0.2, 0.1, 6), 2000);
	EXPECT_EQ(a.dropped, b.dropped);
	EXPECT_EQ(a.late, b.late);
	EXPECT_NE(a.dropped, c.dropped);
	EXPECT_NE(a.late, c.late);
}

TEST(SettingLatency, UnchangedWritesDrawNothing)
{
	/* Repeating every value three more times leaves the k-th new write's fate alone. */
	const Outcome once = observe(model(1, 0.3, 0.3, 8), 2000);
	const Outcome repeated = observe(model(1, 0.3, 0.3, 8), 2000, 3);
	EXPECT_EQ(once.dropped, repeated.dropped);
	EXPECT_EQ(once.late, repeated.late);

	/* Nor does writing the initial settings again. */
	SettingLatency latency(model(1, 1.0, 1.0));
	latency.reset(S(100));
	EXPECT_TRUE(latency.write(0, S(100)));
	EXPECT_EQ(latency.in_effect(1), S(100));
}

TEST(SettingLatency, ALostValueWrittenAgainIsANewWrite)
{
	/* A seed whose first new write is dropped at drop 0.5 and whose second is not. */
	std::uint32_t seed = 0;
	while (seed < 100 && !(observe(model(1, 0.0, 0.5, seed), 2).dropped ==
			       std::vector<bool>{true, false}))
		seed++;
	ASSERT_LT(seed, 100u);
	SettingLatency latency(model(1, 0.0, 0.5, seed));
	latency.reset(S(100));
	ASSERT_FALSE(latency.write(0, S(200))) << "the first write must be lost for this case";
	EXPECT_EQ(latency.in_effect(1), S(100));
	/* The same value set again by accident is no write... */
	EXPECT_TRUE(latency.write(1, S(200)));
	EXPECT_EQ(latency.in_effect(2), S(100));
	/* ...written again on purpose it is, and this one lands. */
	ASSERT_TRUE(latency.write(2, S(200), true)) << "the second write must land for this case";
	EXPECT_EQ(latency.in_effect(3), S(200));
	/* Written again once it was taken: nothing to change, nothing drawn. */
	SettingLatency all_lost(model(1, 0.0, 1.0));
	all_lost.reset(S(100));
	EXPECT_TRUE(all_lost.write(0, S(100), true));
	EXPECT_EQ(all_lost.in_effect(1), S(100));
}
