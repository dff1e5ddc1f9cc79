/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * DelayedSettings: which request a frame was taken with, given a control
 * delay in frames.
 */
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>

#include "autoexposure/delayed_settings.h"
#include "print_settings.h"

using namespace autoexposure;

namespace {

/* Settings told apart by their shutter time; gain and focus ride along. */
ExposureSettings S(double exposure_us)
{
	return ExposureSettings{exposure_us, exposure_us / 1000.0, 0.25};
}

} /* namespace */

TEST(DelayedSettings, FramesBeforeAnyRequestGetTheInitialSettings)
{
	DelayedSettings d(3);
	d.reset(S(100));
	EXPECT_EQ(d.control_delay(), 3u);
	for (std::uint64_t f : {0u, 1u, 2u, 3u, 10u, 1000000u})
		EXPECT_EQ(d.in_effect(f), S(100)) << f;
}

TEST(DelayedSettings, RequestTakesEffectAfterTheDelay)
{
	/* D = 2, request pushed after frame 5: frames up to 6 (= 5 + 2 − 1)
	 * were taken with the initial settings, frames from 7 (= 5 + 2) on
	 * with the request. */
	DelayedSettings d(2);
	d.reset(S(100));
	d.push(5, S(200));
	EXPECT_EQ(d.in_effect(0), S(100));
	EXPECT_EQ(d.in_effect(5), S(100));
	EXPECT_EQ(d.in_effect(6), S(100));
	EXPECT_EQ(d.in_effect(7), S(200));
	EXPECT_EQ(d.in_effect(8), S(200));
	EXPECT_EQ(d.in_effect(100), S(200));
}

TEST(DelayedSettings, SeveralRequests)
{
	/* D = 3: pushes after frames 0, 1 and 4 are in effect from 3, 4 and 7. */
	DelayedSettings d(3);
	d.reset(S(100));
	d.push(0, S(200));
	d.push(1, S(300));
	d.push(4, S(400));
	const double expected[] = {100, 100, 100, 200, 300, 300, 300, 400, 400};
	for (std::uint64_t f = 0; f < 9; f++)
		EXPECT_EQ(d.in_effect(f), S(expected[f])) << "frame " << f;
}

TEST(DelayedSettings, ZeroDelay)
{
	/* D = 0: a request pushed after frame 3 applies to frame 3 itself. */
	DelayedSettings d(0);
	d.reset(S(100));
	d.push(3, S(200));
	EXPECT_EQ(d.in_effect(2), S(100));
	EXPECT_EQ(d.in_effect(3), S(200));
	d.push(4, S(300));
	EXPECT_EQ(d.in_effect(3), S(200));
	EXPECT_EQ(d.in_effect(4), S(300));
}

TEST(DelayedSettings, RingOverflowStillAnswersRecentFrames)
{
	/*
	 * A request after every frame n, and each time the question what
	 * frame n was taken with: the request of frame n − D, S(1000 + n − D),
	 * or the initial settings for n < D (with D = 0 the answer only exists
	 * once the request after frame n is pushed). 200 requests overflow the ring
	 * (D + 2 entries) many times over.
	 */
	for (unsigned delay : {0u, 1u, 2u, 3u, 5u}) {
		DelayedSettings d(delay);
		d.reset(S(100));
		for (std::uint64_t n = 0; n < 200; n++) {
			const ExposureSettings expected =
				n < delay ? S(100) : S(1000.0 + static_cast<double>(n - delay));
			/* With D ≥ 1 the answer is already known before the push. */
			if (delay > 0) {
				ASSERT_EQ(d.in_effect(n), expected) << "D " << delay << ", frame " << n;
			}
			d.push(n, S(1000.0 + static_cast<double>(n)));
			ASSERT_EQ(d.in_effect(n), expected) << "D " << delay << ", frame " << n;
		}
		/* After the last push (frame 199), looking back a little and
		 * ahead: frame f has request min(f − D, 199). */
		for (std::uint64_t f = 199 - 2; f < 199 + delay + 3; f++) {
			const std::uint64_t request = std::min<std::uint64_t>(f - delay, 199);
			const ExposureSettings expected = S(1000.0 + static_cast<double>(request));
			EXPECT_EQ(d.in_effect(f), expected) << "D " << delay << ", frame " << f;
		}
	}
}

TEST(DelayedSettings, SparseRequestsOverflowingTheRing)
{
	/* D = 3 (ring of 5), a request after every 4th frame: request k after
	 * frame 4k applies to frames 4k + 3 … 4k + 6. */
	DelayedSettings d(3);
	d.reset(S(100));
	for (std::uint64_t n = 0; n < 100; n++) {
		ExposureSettings expected = S(100);
		if (n >= 3)
			expected = S(1000.0 + static_cast<double>((n - 3) / 4));
		ASSERT_EQ(d.in_effect(n), expected) << "frame " << n;
		if (n % 4 == 0)
			d.push(n, S(1000.0 + static_cast<double>(n / 4)));
	}
}

TEST(DelayedSettings, ResetForgetsRequests)
{
	DelayedSettings d(1);
	d.reset(S(100));
	d.push(0, S(200));
	ASSERT_EQ(d.in_effect(1), S(200));
	d.reset(S(50));
	EXPECT_EQ(d.in_effect(1), S(50));
	EXPECT_EQ(d.in_effect(1000), S(50));
}

TEST(DelayedSettings, ChangingTheDelay)
{
	DelayedSettings d(2);
	d.set_control_delay(4);
	EXPECT_EQ(d.control_delay(), 4u);
	d.reset(S(100));
	d.push(10, S(200));
	EXPECT_EQ(d.in_effect(13), S(100));
	EXPECT_EQ(d.in_effect(14), S(200));
}

TEST(DelayedSettings, PairedPrefersMetadata)
{
	DelayedSettings d(1);
	d.reset(S(100));
	d.push(0, S(200));
	const ExposureSettings meta{777.0, 1.5, 0.75};
	/* With metadata the frame's own record wins over the request history. */
	EXPECT_EQ(d.paired(1, &meta), meta);
	EXPECT_EQ(d.paired(0, &meta), meta);
	/* Without it the history answers. */
	EXPECT_EQ(d.paired(1, nullptr), S(200));
	EXPECT_EQ(d.paired(0, nullptr), S(100));
}
