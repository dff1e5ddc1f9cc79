/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * No heap allocation per frame in steady state (issue 18, item 4): every
 * method runs in closed loop through ExposureLoop, as the element runs it,
 * on a simulated linear camera; after a warm-up, the allocations made inside
 * ExposureLoop::process() over 100 frames are counted and must be none.
 *
 * counting_allocator.h replaces malloc; set AE_ALLOCATION_TRACE=1 to print
 * a stack for each counted allocation.
 */
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "autoexposure/controller.h"
#include "autoexposure/exposure_loop.h"
#include "autoexposure/image_view.h"
#include "autoexposure/metering.h"
#include "autoexposure/sim/frame_renderer.h"
#include "autoexposure/sim/scene_source.h"

#include "counting_allocator.h"

namespace {

namespace ae = autoexposure;
namespace sim = autoexposure::sim;

/*
 * A linear camera: the frame shown is the pre-rendered level nearest to
 * exposure × gain, levels a quarter of an EV apart (rendering inside the
 * loop would make each frame cost milliseconds).
 */
class Camera
{
public:
	static constexpr double kMinEv = 20.0;
	static constexpr double kMaxEv = 400000.0;
	static constexpr double kLevelsPerEv = 4.0;

	Camera(ae::PixelFormat format, int width, int height) : format_(format), w_(width), h_(height)
	{
		std::string error;
		std::shared_ptr<const sim::SceneSource> scene =
			sim::SceneSource::open("builtin:default", &error);
		EXPECT_TRUE(scene) << error;
		if (!scene)
			return;
		sim::FrameRenderer renderer(scene);
		const bool sixteen = format == ae::PixelFormat::Gray16;
		renderer.set_format({sixteen ? sim::OutputFormat::Gray16 : sim::OutputFormat::Gray8,
				     width, height});
		const int bpp = sixteen ? 2 : 1;
		const int levels = static_cast<int>(std::log2(kMaxEv / kMinEv) * kLevelsPerEv) + 1;
		for (int i = 0; i < levels; i++) {
			frames_.emplace_back(static_cast<std::size_t>(width) * height * bpp);
			sim::FrameRequest req;
			req.index = static_cast<std::uint64_t>(i);
			req.settings.exposure_us = kMinEv * std::exp2(i / kLevelsPerEv);
			req.settings.focus = 0.5;
			renderer.render(req, frames_.back().data(), width * bpp);
		}
	}

	bool ready() const { return !frames_.empty(); }

	ae::ImageView view(const ae::ExposureSettings &s) const
	{
		const double ev = ae::exposure_value_us(s);
		const int last = static_cast<int>(frames_.size()) - 1;
		int i = static_cast<int>(std::lround(std::log2(std::max(ev, kMinEv) / kMinEv) * kLevelsPerEv));
		i = std::min(std::max(i, 0), last);
		const std::uint8_t *d = frames_[static_cast<std::size_t>(i)].data();
		return format_ == ae::PixelFormat::Gray16 ? ae::ImageView::gray16(d, w_, h_, w_ * 2, 12)
							  : ae::ImageView::gray8(d, w_, h_, w_);
	}

private:
	ae::PixelFormat format_;
	int w_, h_;
	std::vector<std::vector<std::uint8_t>> frames_;
};

struct Case {
	ae::Algorithm algorithm;
	ae::PixelFormat format;
	int width, height;
	bool reported; /* frames carry their settings (a FROM_SOURCE meta) */
	bool target;   /* one detected target in every frame */
	/* Where a method still allocates per frame (the case is skipped), or nullptr. */
	const char *allocates = nullptr;
};

std::string case_name(const testing::TestParamInfo<Case> &info)
{
	const Case &c = info.param;
	std::string s = ae::algorithm_name(c.algorithm);
	for (char &ch : s)
		if (ch == '-')
			ch = '_';
	s += c.format == ae::PixelFormat::Gray16 ? "_gray16_" : "_gray8_";
	s += std::to_string(c.width) + "x" + std::to_string(c.height);
	s += c.reported ? "_reported" : "_measured";
	if (c.target)
		s += "_target";
	return s;
}

void PrintTo(const Case &c, std::ostream *os)
{
	*os << ae::algorithm_name(c.algorithm) << (c.format == ae::PixelFormat::Gray16 ? " GRAY16 " : " GRAY8 ")
	    << c.width << "x" << c.height << (c.reported ? " reported" : " measured")
	    << (c.target ? " target" : "");
}

class NoAllocation : public testing::TestWithParam<Case>
{
};

constexpr int kWarmUpFrames = 150;
/* The grid searches' first round is a 210-cell scan: steady state begins after it. */
constexpr int kGridWarmUpFrames = 600;
constexpr int kCountedFrames = 100;
constexpr unsigned kCameraDelay = 2; /* frames until a request shows */

TEST_P(NoAllocation, SteadyStateProcessDoesNotAllocate)
{
	const Case &c = GetParam();
	Camera camera(c.format, c.width, c.height);
	ASSERT_TRUE(camera.ready());

	std::string error;
	std::unique_ptr<ae::Controller> controller = ae::create_controller(c.algorithm, &error);
	ASSERT_TRUE(controller) << error;
	ae::ExposureLimits limits;
	limits.exposure_min_us = 20.0;
	limits.exposure_max_us = 33000.0;
	limits.gain_min_db = 0.0;
	limits.gain_max_db = 12.0;
	ae::ExposureLoop loop;
	loop.set_controller(controller.get());
	loop.set_limits(limits);
	ae::ExposureSettings start;
	start.exposure_us = 1000.0;
	start.focus = 0.5;
	start = loop.start(start, true);

	const ae::MeteringSpec metering;
	ae::TargetList targets;
	if (c.target) {
		ae::TargetQuad q;
		const double corners[8] = {0.45, 0.58, 0.55, 0.58, 0.55, 0.42, 0.45, 0.42};
		std::copy(corners, corners + 8, q.corners);
		targets.push_back(q);
	}

	/* The camera's settings frame by frame: requests land kCameraDelay frames on. */
	const bool grid = c.algorithm == ae::Algorithm::ParticleFilter ||
			  c.algorithm == ae::Algorithm::Sweep;
	const int warm_up = grid ? kGridWarmUpFrames : kWarmUpFrames;
	std::vector<ae::ExposureSettings> in_effect(warm_up + kCountedFrames + kCameraDelay + 1,
						    start);
	long allocations = 0;
	int requests = 0;
	for (int n = 0; n < warm_up + kCountedFrames; n++) {
		const ae::ImageView view = camera.view(in_effect[n]);
		ae::LoopInput in;
		in.image = &view;
		in.metering = &metering;
		in.reported = c.reported ? &in_effect[n] : nullptr;
		in.targets = &targets;
		ae::LoopStep step;
		if (n < warm_up) {
			step = loop.process(in);
		} else {
			Counting counting;
			step = loop.process(in);
			allocations += counting.count();
			requests += step.output.has_request;
		}
		if (step.output.has_request)
			for (std::size_t k = n + kCameraDelay; k < in_effect.size(); k++)
				in_effect[k] = step.output.request;
	}
	std::printf("%s: %ld allocations in %d frames (%d requests)\n", controller->name(),
		    allocations, kCountedFrames, requests);
	if (c.allocates)
		GTEST_SKIP() << "not allocation-free yet (" << allocations << " allocations in "
			     << kCountedFrames << " frames): " << c.allocates;
	EXPECT_EQ(allocations, 0) << "heap allocations in " << kCountedFrames
				  << " frames after a warm-up of " << warm_up
				  << " (rerun with AE_ALLOCATION_TRACE=1 for their stacks)";
}

/* The counter itself must see an allocation, or the test asserts nothing. */
TEST(NoAllocationCounter, SeesAllocations)
{
	long seen = 0;
	{
		Counting counting;
		std::vector<int> *v = new std::vector<int>(1000);
		void *p = nullptr;
		EXPECT_EQ(posix_memalign(&p, 64, 4096), 0);
		free(p);
		delete v;
		seen = counting.count();
	}
	EXPECT_EQ(seen, 3);
}

std::vector<Case> all_cases()
{
	const ae::Algorithm algorithms[] = {
		ae::Algorithm::Mean,          ae::Algorithm::GammaLinear, ae::Algorithm::GammaNonlinear,
		ae::Algorithm::GradientAscent, ae::Algorithm::NoiseAware,  ae::Algorithm::ParticleFilter,
		ae::Algorithm::Sweep,
	};
	std::vector<Case> cases;
	for (ae::Algorithm a : algorithms) {
		cases.push_back({a, ae::PixelFormat::Gray8, 752, 480, true, false});
		cases.push_back({a, ae::PixelFormat::Gray16, 752, 480, true, false});
		cases.push_back({a, ae::PixelFormat::Gray8, 1280, 800, false, false});
	}
	cases.push_back({ae::Algorithm::DetectionFocus, ae::PixelFormat::Gray8, 752, 480, true, true,
			 "draw_target_mask() (its masks and OpenCV's drawing and blur)"});
	cases.push_back({ae::Algorithm::GradientAscent, ae::PixelFormat::Gray8, 752, 480, true, true});
	return cases;
}

INSTANTIATE_TEST_SUITE_P(Methods, NoAllocation, testing::ValuesIn(all_cases()), case_name);

} /* namespace */

int main(int argc, char **argv)
{
	counting_allocator_init();
	testing::InitGoogleTest(&argc, argv);
	return RUN_ALL_TESTS();
}
