/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <tuple>
#include <vector>

#include "autoexposure/controller.h"
#include "autoexposure/metering.h"
#include "autoexposure/sim/closed_loop.h"
#include "autoexposure/sim/scene_source.h"

namespace autoexposure::sim {

/**
 * A rig's still scene as the rig sees it, for the closed-loop test of the
 * element's rigs and ae-bench --rig: one simulated camera per view of one
 * scene (SceneWindow), and the metric a setting gets on one camera's view
 * or on all views stacked as the rig stacks them (RigMosaic, its metering),
 * averaged over noise draws. The oracle is the best setting of a log sweep
 * of the exposure value, shutter up to the limits' largest, then gain.
 */
class RigOracle
{
public:
	/** Camera c sees @p views[c] of @p scene, its noise seeded @p first_seed + c. */
	RigOracle(const std::shared_ptr<const SceneSource> &scene,
		  const std::vector<NormalizedRect> &views, int width, int height,
		  std::uint32_t first_seed, Algorithm algorithm, const ExposureLimits &limits,
		  int noise_frames, double focus);

	int cameras() const { return static_cast<int>(cameras_.size()); }
	SimulatedCamera &camera(int c) { return *cameras_[static_cast<std::size_t>(c)]; }
	const ExposureLimits &limits() const { return limits_; }

	/**
	 * The method's metric of @p s on camera @p camera's view, or on all
	 * views stacked (−1), the mean over the noise draws of frames 0 ..
	 * noise_frames − 1; kept per setting, as a still scene allows.
	 */
	double metric(const ExposureSettings &s, int camera);
	/** Exposure value @p ev_us as shutter up to the limits' largest, then gain. */
	ExposureSettings at(double ev_us) const;
	/** The best exposure value of a log sweep of @p steps + 1 from 20 µs to
	 * the largest, for @p camera (−1: all); its metric in *best_metric. */
	double oracle(int camera, int steps, double *best_metric);
	/** How far @p m meets the goal against the oracle's @p best: 1 is as good. */
	double ratio(double m, double best) const;

private:
	Algorithm algorithm_;
	std::vector<std::unique_ptr<SimulatedCamera>> cameras_;
	ExposureLimits limits_;
	int noise_frames_;
	double focus_;
	MetricGoal goal_;
	std::map<std::tuple<int, double, double>, double> known_;
};

} /* namespace autoexposure::sim */
