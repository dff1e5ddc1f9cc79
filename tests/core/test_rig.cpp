/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "autoexposure/mean_controller.h"
#include "autoexposure/rig.h"

using namespace autoexposure;

namespace {

constexpr std::int64_t kPeriodNs = 33'333'333;

/* A flat Gray8 picture whose level grows with the exposure value. */
struct FlatCamera {
	explicit FlatCamera(double luma_per_us) : gain_per_us(luma_per_us) {}
	double gain_per_us; /* luma steps per µs of exposure value */
	std::vector<std::uint8_t> pixels = std::vector<std::uint8_t>(64 * 48);
	ImageView view;
	ExposureSettings taken;

	const ImageView &take(const ExposureSettings &s)
	{
		taken = s;
		const double level = std::min(255.0, gain_per_us * exposure_value_us(s));
		std::fill(pixels.begin(), pixels.end(), static_cast<std::uint8_t>(std::lround(level)));
		view = ImageView::gray8(pixels.data(), 64, 48, 64);
		return view;
	}
};

RigFrame frame_at(std::uint64_t n, const ImageView *image, const ExposureSettings *reported,
		  const ExposureLimits &limits = ExposureLimits())
{
	RigFrame f;
	f.frame = n;
	f.timestamp_ns = static_cast<std::int64_t>(n) * kPeriodNs;
	f.image = image;
	f.reported = reported;
	f.limits = limits;
	return f;
}

std::vector<std::uint8_t> level_pixels(int w, int h, std::uint8_t level)
{
	return std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h, level);
}

/* A rig of two cameras, a's controller deciding. */
class RigPair : public ::testing::Test
{
protected:
	RigPair() : a(rig.join(0.0, &controller)), b(rig.join(0.0, nullptr)) {}

	Rig rig{"pair"};
	MeanController controller;
	const Rig::MemberId a;
	const Rig::MemberId b;
	FlatCamera ca{0.01};
	FlatCamera cb{0.01};
};

} /* namespace */

TEST(RigMosaic, StacksViewsWithASeamMeteringLeavesOut)
{
	auto a = level_pixels(32, 10, 50);
	auto b = level_pixels(32, 30, 200);
	RigMosaic m;
	m.add(ImageView::gray8(a.data(), 32, 10, 32), nullptr);
	TargetList targets(1);
	for (int c = 0; c < 8; c += 2) {
		targets[0].corners[c] = 0.5;
		targets[0].corners[c + 1] = c < 4 ? 0.0 : 1.0;
	}
	m.add(ImageView::gray8(b.data(), 32, 30, 32), &targets);
	const ImageView v = m.view();
	ASSERT_TRUE(v.valid());
	EXPECT_EQ(v.width, 32);
	EXPECT_EQ(v.height, 10 + m.seam_rows() + 30);
	const MeteringResult r = meter(v, m.metering());
	/* Pixel-weighted: (10·50 + 30·200) / 40 of 255. */
	EXPECT_NEAR(r.mean, (10 * 50.0 + 30 * 200.0) / 40.0 / 255.0, 1e-4);
	/* The seam blends: no step larger than the whole step over seam + 1 rows. */
	std::vector<std::uint16_t> row(32), prev(32);
	v.luma_row(0, prev.data());
	for (int y = 1; y < v.height; y++) {
		v.luma_row(y, row.data());
		EXPECT_LE(std::abs(int(row[0]) - int(prev[0])),
			  int(std::ceil((200 - 50) * 257.0 / (m.seam_rows() + 1))) + 1)
			<< "row " << y;
		prev = row;
	}
	/* The second view's target spans its rows of the mosaic. */
	ASSERT_EQ(m.targets().size(), 1u);
	EXPECT_NEAR(m.targets()[0].bounds().y, double(m.view_row(1)) / v.height, 1e-9);
	EXPECT_NEAR(m.targets()[0].bounds().height, 30.0 / v.height, 1e-9);
}

TEST(RigMosaic, ResamplesAViewOfAnotherWidth)
{
	auto a = level_pixels(40, 20, 10);
	auto b = level_pixels(20, 10, 90);
	RigMosaic m;
	m.add(ImageView::gray8(a.data(), 40, 20, 40), nullptr);
	m.add(ImageView::gray8(b.data(), 20, 10, 20), nullptr);
	EXPECT_EQ(m.view().width, 40);
	EXPECT_EQ(m.view().height, 20 + m.seam_rows() + 20);
	EXPECT_NEAR(meter(m.view(), m.metering()).mean, 50.0 / 255.0, 1e-4);
}

TEST_F(RigPair, DecidesAnInstantOnceEveryMemberGaveItsFrame)
{
	cb.gain_per_us = 0.002;
	const ExposureSettings s;
	RigDecision da = rig.submit(a, frame_at(0, &ca.take(s), &s));
	RigDecision db = rig.submit(b, frame_at(0, &cb.take(s), &s));
	EXPECT_EQ(da.instants, 0u);
	/* Decided by this very submit, for the frames of the next instant on. */
	EXPECT_EQ(db.instants, 1u);
	EXPECT_EQ(db.id, 0u);
	da = rig.submit(a, frame_at(1, &ca.take(s), &s));
	EXPECT_EQ(da.instants, 1u);
	EXPECT_EQ(da.present, 2u);
	EXPECT_FALSE(da.partial);
	EXPECT_EQ(da.members, 2u);
	EXPECT_GT(da.id, 0u);
}

TEST_F(RigPair, EveryMemberTakesTheSameSettingsAndConverges)
{
	cb.gain_per_us = 0.002;
	controller.set_target(0.4);
	/* One view 5× as bright as the other: the rig's mean is their mean. */
	ExposureSettings sa, sb;
	sa.exposure_us = sb.exposure_us = 1000.0;
	sa.gain_db = sb.gain_db = 0.0;
	std::uint64_t last_id = 0;
	double mean = 0.0;
	for (std::uint64_t n = 0; n < 40; n++) {
		ASSERT_EQ(sa, sb) << "frame " << n;
		const ImageView &va = ca.take(sa);
		const ImageView &vb = cb.take(sb);
		const RigDecision da = rig.submit(a, frame_at(n, &va, &sa));
		const RigDecision db = rig.submit(b, frame_at(n, &vb, &sb));
		ASSERT_EQ(da.id, db.id);
		ASSERT_EQ(da.request, db.request);
		if (da.id != last_id) {
			sa = da.request;
			sb = db.request;
			last_id = da.id;
		}
		mean = (std::min(255.0, 0.01 * exposure_value_us(sa)) +
			std::min(255.0, 0.002 * exposure_value_us(sb))) / 2.0 / 255.0;
	}
	EXPECT_NEAR(mean, 0.4, 0.4 * 0.05);
}

TEST_F(RigPair, OffsetShiftsEachMembersShutter)
{
	rig.set_offset(b, 1.0); /* a camera 1 EV less sensitive */
	ExposureSettings s;
	s.exposure_us = 2000.0;
	ExposureSettings s2 = s;
	s2.exposure_us = 4000.0;
	rig.submit(a, frame_at(0, &ca.take(s), &s));
	rig.submit(b, frame_at(0, &cb.take(s2), &s2));
	const RigDecision da = rig.submit(a, frame_at(1, &ca.take(s), &s));
	const RigDecision db = rig.submit(b, frame_at(1, &cb.take(s2), &s2));
	EXPECT_EQ(da.settings, db.settings);
	EXPECT_NEAR(db.request.exposure_us, 2.0 * da.request.exposure_us, 1e-9);
}

TEST_F(RigPair, DecidesWithinTheIntersectionOfTheLimits)
{
	rig.set_offset(b, 1.0);
	ExposureLimits la, lb;
	la.exposure_min_us = 100.0;
	la.exposure_max_us = 10000.0;
	lb.exposure_min_us = 1000.0;
	lb.exposure_max_us = 50000.0; /* offset 1 EV: 500 .. 25000 in the rig's terms */
	lb.gain_max_db = 12.0;
	const ExposureSettings s;
	rig.submit(a, frame_at(0, &ca.take(s), &s, la));
	const RigDecision d = rig.submit(b, frame_at(0, &cb.take(s), &s, lb));
	EXPECT_TRUE(d.warning.empty()) << d.warning;
	const ExposureLimits l = rig.limits();
	EXPECT_DOUBLE_EQ(l.exposure_min_us, 500.0);
	EXPECT_DOUBLE_EQ(l.exposure_max_us, 10000.0);
	EXPECT_DOUBLE_EQ(l.gain_max_db, 12.0);
	EXPECT_FALSE(rig.submit(a, frame_at(1, &ca.take(s), &s, la)).limits_empty);
}

TEST_F(RigPair, SaysSoWhenTheLimitsDoNotOverlap)
{
	ExposureLimits la, lb;
	la.exposure_min_us = 10.0;
	la.exposure_max_us = 100.0;
	lb.exposure_min_us = 1000.0;
	lb.exposure_max_us = 5000.0;
	const ExposureSettings s;
	std::string warnings = rig.submit(a, frame_at(0, &ca.take(s), &s, la)).warning;
	warnings += rig.submit(b, frame_at(0, &cb.take(s), &s, lb)).warning;
	const RigDecision d = rig.submit(a, frame_at(1, &ca.take(s), &s, la));
	warnings += d.warning;
	EXPECT_TRUE(d.limits_empty);
	EXPECT_NE(warnings.find("do not overlap"), std::string::npos) << warnings;
	EXPECT_EQ(rig.limits().exposure_max_us, 100.0);
	/* Once only. */
	EXPECT_TRUE(rig.submit(b, frame_at(1, &cb.take(s), &s, lb)).warning.empty());
}

TEST_F(RigPair, WaitsForALateMemberUpToTheBoundThenDecidesWithoutIt)
{
	rig.set_max_wait_frames(1);
	const ExposureSettings s;
	rig.submit(a, frame_at(0, &ca.take(s), &s));
	rig.submit(b, frame_at(0, &cb.take(s), &s));
	/* b falls behind: a's frames 1 and 2 wait for it… */
	rig.submit(a, frame_at(1, &ca.take(s), &s));
	RigDecision d = rig.submit(a, frame_at(2, &ca.take(s), &s));
	EXPECT_EQ(d.instants, 1u);
	/* …one frame: with a's frame 3, instant 1 is decided without b. */
	rig.submit(a, frame_at(3, &ca.take(s), &s));
	d = rig.submit(a, frame_at(4, &ca.take(s), &s));
	EXPECT_GE(d.instants, 2u);
	EXPECT_GE(d.partial_instants, 1u);
	/* b's frame 1 comes after its instant was decided: late, dropped, said once. */
	std::string warnings = rig.submit(b, frame_at(1, &cb.take(s), &s)).warning;
	d = rig.submit(b, frame_at(2, &cb.take(s), &s));
	warnings += d.warning;
	EXPECT_GE(d.late_frames, 1u);
	EXPECT_NE(warnings.find("after its instant"), std::string::npos) << warnings;
}

TEST_F(RigPair, PairsByFrameNumberWithoutTimestamps)
{
	const ExposureSettings s;
	for (std::uint64_t n = 0; n < 3; n++) {
		RigFrame fa = frame_at(n, &ca.take(s), &s), fb = frame_at(n, &cb.take(s), &s);
		fa.timestamp_ns = fb.timestamp_ns = -1;
		rig.submit(a, fa);
		rig.submit(b, fb);
	}
	RigFrame f = frame_at(3, &ca.take(s), &s);
	f.timestamp_ns = -1;
	const RigDecision d = rig.submit(a, f);
	EXPECT_EQ(d.instants, 3u);
	EXPECT_EQ(d.partial_instants, 0u);
}

TEST_F(RigPair, AMemberThatStopsIsNoLongerWaitedFor)
{
	const ExposureSettings s;
	rig.submit(a, frame_at(0, &ca.take(s), &s));
	rig.submit(b, frame_at(0, &cb.take(s), &s));
	std::string warnings;
	RigDecision d;
	for (std::uint64_t n = 1; n < 12; n++) {
		d = rig.submit(a, frame_at(n, &ca.take(s), &s));
		warnings += d.warning;
	}
	EXPECT_NE(warnings.find("sent no frame"), std::string::npos) << warnings;
	EXPECT_EQ(d.members, 1u);
	/* Away: every frame of a is decided at once, no more waiting. */
	const std::uint64_t before = d.instants;
	rig.submit(a, frame_at(12, &ca.take(s), &s));
	d = rig.submit(a, frame_at(13, &ca.take(s), &s));
	EXPECT_EQ(d.instants, before + 2);
	/* Back: it takes part again. */
	rig.submit(b, frame_at(14, &cb.take(s), &s));
	d = rig.submit(a, frame_at(14, &ca.take(s), &s));
	EXPECT_EQ(d.members, 2u);
}

TEST(Rig, LeavingDecidesTheInstantWaitingForTheOneWhoLeft)
{
	Rig rig("pair");
	MeanController ca_controller, cb_controller;
	const Rig::MemberId a = rig.join(0.0, &ca_controller);
	const Rig::MemberId b = rig.join(0.0, &cb_controller);
	FlatCamera ca{0.01}, cb{0.01};
	const ExposureSettings s;
	rig.submit(a, frame_at(0, &ca.take(s), &s));
	rig.submit(b, frame_at(0, &cb.take(s), &s));
	rig.submit(b, frame_at(1, &cb.take(s), &s));
	EXPECT_EQ(rig.joined(), 2u);
	/* a, whose controller decides, leaves: b's goes on, instant 1 is decided. */
	rig.leave(a, "stopped");
	EXPECT_EQ(rig.joined(), 1u);
	const RigDecision d = rig.submit(b, frame_at(2, &cb.take(s), &s));
	EXPECT_GE(d.instants, 2u);
	EXPECT_EQ(d.members, 1u);
	EXPECT_NE(d.warning.find("left"), std::string::npos) << d.warning;
}

TEST(Rig, AMemberJoiningLaterAdoptsTheRigsSettings)
{
	Rig rig("pair");
	MeanController controller;
	const Rig::MemberId a = rig.join(0.0, &controller);
	FlatCamera ca{0.01}, cc{0.01};
	ExposureSettings s;
	s.exposure_us = 100.0;
	RigDecision d;
	for (std::uint64_t n = 0; n < 10; n++) {
		d = rig.submit(a, frame_at(n, &ca.take(s), &s));
		s = d.request;
	}
	ASSERT_GT(d.id, 0u);
	const Rig::MemberId c = rig.join(0.0, nullptr);
	ExposureSettings other;
	other.exposure_us = 77.0;
	const RigDecision dc = rig.submit(c, frame_at(10, &cc.take(other), &other));
	d = rig.submit(a, frame_at(10, &ca.take(s), &s));
	EXPECT_EQ(dc.id, d.id);
	EXPECT_EQ(dc.settings, d.settings);
	EXPECT_EQ(dc.request, d.request);
	EXPECT_NE(dc.request, other);
}

TEST(RigRegistry, OneRigPerGroupWhileHeld)
{
	auto a = RigRegistry::instance().rig("left-right");
	auto b = RigRegistry::instance().rig("left-right");
	auto c = RigRegistry::instance().rig("other");
	EXPECT_EQ(a.get(), b.get());
	EXPECT_NE(a.get(), c.get());
	EXPECT_EQ(RigRegistry::instance().rig(""), nullptr);
}

TEST_F(RigPair, DecidesNothingWhileAMemberCannotWriteItsCameraYet)
{
	const ExposureSettings s;
	RigDecision d;
	for (std::uint64_t n = 0; n < 3; n++) {
		rig.submit(a, frame_at(n, &ca.take(s), &s));
		RigFrame fb = frame_at(n, &cb.take(s), &s);
		fb.ready = false;
		d = rig.submit(b, fb);
		EXPECT_EQ(d.id, 0u) << "frame " << n;
	}
	for (std::uint64_t n = 3; n < 6; n++) {
		rig.submit(a, frame_at(n, &ca.take(s), &s));
		d = rig.submit(b, frame_at(n, &cb.take(s), &s));
	}
	EXPECT_GT(d.id, 0u);
}

TEST_F(RigPair, DoesNotJudgeAnInstantTakenWithTwoSettings)
{
	ExposureSettings sa, sb;
	sa.exposure_us = 1000.0;
	sb.exposure_us = 2000.0;
	rig.submit(a, frame_at(0, &ca.take(sa), &sa));
	rig.submit(b, frame_at(0, &cb.take(sb), &sb));
	const RigDecision d = rig.submit(a, frame_at(1, &ca.take(sa), &sa));
	EXPECT_EQ(d.mismatched_instants, 1u);
	EXPECT_EQ(d.output.has_request, false);
}

TEST_F(RigPair, HandsADecisionToTheFramesAfterTheNewestAnyMemberGave)
{
	const ExposureSettings s;
	/* a is a frame ahead when b completes instant 0. */
	rig.submit(a, frame_at(0, &ca.take(s), &s));
	rig.submit(a, frame_at(1, &ca.take(s), &s));
	RigDecision db = rig.submit(b, frame_at(0, &cb.take(s), &s));
	ASSERT_EQ(db.instants, 1u);
	EXPECT_EQ(db.id, 0u);
	/* Instant 1 was given already (by a): b's frame 1 must not take it either… */
	db = rig.submit(b, frame_at(1, &cb.take(s), &s));
	EXPECT_EQ(db.id, 0u);
	/* …both take it with frame 2. */
	const RigDecision da = rig.submit(a, frame_at(2, &ca.take(s), &s));
	db = rig.submit(b, frame_at(2, &cb.take(s), &s));
	EXPECT_GT(da.id, 0u);
	EXPECT_EQ(da.id, db.id);
}

TEST_F(RigPair, TimeStartingAgainStartsThePairingAfresh)
{
	const ExposureSettings s;
	for (std::uint64_t n = 100; n < 103; n++) {
		rig.submit(a, frame_at(n, &ca.take(s), &s));
		rig.submit(b, frame_at(n, &cb.take(s), &s));
	}
	RigDecision d = rig.submit(a, frame_at(0, &ca.take(s), &s));
	const std::uint64_t before = d.instants;
	d = rig.submit(b, frame_at(0, &cb.take(s), &s));
	EXPECT_EQ(d.instants, before + 1);
	EXPECT_EQ(d.late_frames, 0u);
}
