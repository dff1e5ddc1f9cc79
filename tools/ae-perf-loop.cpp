/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * BM_Loop/…: what the control loop costs per frame besides the controller,
 * at 1280×800 GRAY8, side by side with the path the element took before
 * ExposureLoop (meter() and DelayedSettings): the loop's bookkeeping
 * (pairing, requests, delay measurement, step checks, cycle watch) is the
 * difference. The controller asks for ×1.2 and ÷1.2 in turn, so that every
 * frame carries a request and a step to check.
 *
 *   taskset -c 0 build/tools/ae-perf --benchmark_filter=BM_Loop \
 *       --benchmark_repetitions=9 --benchmark_report_aggregates_only=true
 *
 * BM_Rig/…: one instant of a two-camera rig (both frames handed over and
 * decided on as one), beside two cameras each with its own loop: the
 * difference is the rig's bookkeeping (copies of the views, the stacked
 * image, pairing, limits). BM_Rig_pairing: the same without pictures, the
 * pairing and decisions alone.
 */
#include <cstdint>
#include <vector>

#include <benchmark/benchmark.h>

#include "autoexposure/delayed_settings.h"
#include "autoexposure/exposure_loop.h"
#include "autoexposure/metering.h"
#include "autoexposure/rig.h"

namespace ae = autoexposure;

namespace {

constexpr int kWidth = 1280;
constexpr int kHeight = 800;

/* Two frames of different brightness, so that the steps show. */
struct Frames {
	std::vector<std::uint8_t> dark, bright;
	ae::ImageView view[2];
	Frames() : dark(kWidth * kHeight), bright(kWidth * kHeight)
	{
		for (std::size_t i = 0; i < dark.size(); i++) {
			dark[i] = static_cast<std::uint8_t>(40 + (i * 7919 % 61));
			bright[i] = static_cast<std::uint8_t>(dark[i] * 6 / 5);
		}
		view[0] = ae::ImageView::gray8(dark.data(), kWidth, kHeight, kWidth);
		view[1] = ae::ImageView::gray8(bright.data(), kWidth, kHeight, kWidth);
	}
};

class Stepping : public ae::Controller
{
public:
	const char *name() const override { return "stepping"; }
	void configure(const ae::ExposureLimits &, const ae::ExposureSettings &) override {}
	ae::ControllerOutput process(const ae::FrameContext &frame) override
	{
		ae::ControllerOutput out;
		out.has_request = true;
		out.request = frame.taken_with;
		out.request.exposure_us *= (n_++ % 2) ? 1.0 / 1.2 : 1.2;
		return out;
	}

private:
	unsigned n_ = 0;
};

/* Before ExposureLoop: meter, pair by the request history, record the request. */
void BM_Loop_meter_and_delayed_settings(benchmark::State &state)
{
	Frames f;
	const ae::MeteringSpec spec{};
	Stepping ctrl;
	ae::DelayedSettings history(2);
	history.reset(ae::ExposureSettings{});
	std::uint64_t n = 0;
	for (auto _ : state) {
		ae::FrameContext ctx;
		ctx.frame = n;
		ctx.image = &f.view[n % 2];
		ctx.metering = &spec;
		ctx.meter = ae::meter(*ctx.image, spec);
		ctx.taken_with = history.paired(n, nullptr);
		const ae::ControllerOutput out = ctrl.process(ctx);
		if (out.has_request)
			history.push(n, out.request);
		benchmark::DoNotOptimize(out);
		n++;
	}
}
BENCHMARK(BM_Loop_meter_and_delayed_settings)->Unit(benchmark::kMicrosecond);

/* ExposureLoop with @p delay (0: measured) and frames that report (or not). */
void BM_Loop_exposure_loop(benchmark::State &state, unsigned delay, bool reported)
{
	Frames f;
	const ae::MeteringSpec spec{};
	Stepping ctrl;
	ae::ExposureLoop loop(delay);
	loop.set_controller(&ctrl);
	ae::ExposureLimits limits;
	limits.exposure_min_us = 1.0;
	limits.exposure_max_us = 1e7;
	loop.set_limits(limits);
	loop.start(ae::ExposureSettings{}, true);
	ae::ExposureSettings settings;
	for (auto _ : state) {
		ae::LoopInput in;
		in.image = &f.view[loop.frames() % 2];
		in.metering = &spec;
		in.reported = reported ? &settings : nullptr;
		const ae::LoopStep step = loop.process(in);
		benchmark::DoNotOptimize(step);
	}
}
BENCHMARK_CAPTURE(BM_Loop_exposure_loop, reported, 0u, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Loop_exposure_loop, measured, 0u, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Loop_exposure_loop, configured_2, 2u, false)->Unit(benchmark::kMicrosecond);

ae::ExposureLimits wide_limits()
{
	ae::ExposureLimits limits;
	limits.exposure_min_us = 1.0;
	limits.exposure_max_us = 1e7;
	return limits;
}

/* Two cameras, each with its own loop: what a rig's instant is compared with. */
void BM_Rig_two_loops(benchmark::State &state)
{
	Frames f;
	const ae::MeteringSpec spec{};
	Stepping ctrl[2];
	ae::ExposureLoop loop[2];
	for (int c = 0; c < 2; c++) {
		loop[c].set_controller(&ctrl[c]);
		loop[c].set_limits(wide_limits());
		loop[c].start(ae::ExposureSettings{}, true);
	}
	ae::ExposureSettings settings;
	for (auto _ : state) {
		for (int c = 0; c < 2; c++) {
			ae::LoopInput in;
			in.image = &f.view[(loop[c].frames() + c) % 2];
			in.metering = &spec;
			in.reported = &settings;
			benchmark::DoNotOptimize(loop[c].process(in));
		}
	}
}
BENCHMARK(BM_Rig_two_loops)->Unit(benchmark::kMicrosecond);

/* One instant of a rig of two cameras (@p pictures false: frames without images). */
void BM_Rig(benchmark::State &state, bool pictures)
{
	Frames f;
	Stepping ctrl;
	ae::Rig rig("bench");
	const ae::Rig::MemberId id[2] = {rig.join(0.0, &ctrl), rig.join(0.0, nullptr)};
	ae::ExposureSettings settings;
	std::uint64_t n = 0;
	for (auto _ : state) {
		for (int c = 0; c < 2; c++) {
			ae::RigFrame frame;
			frame.frame = n;
			frame.timestamp_ns = static_cast<std::int64_t>(n) * 33'333'333;
			frame.period_ns = 33'333'333;
			frame.image = pictures ? &f.view[(n + c) % 2] : nullptr;
			frame.reported = &settings;
			frame.limits = wide_limits();
			benchmark::DoNotOptimize(rig.submit(id[c], frame));
		}
		n++;
	}
}
BENCHMARK_CAPTURE(BM_Rig, instant, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Rig, pairing, false)->Unit(benchmark::kMicrosecond);

} /* namespace */
