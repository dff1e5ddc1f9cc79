/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/rig_oracle.h"

#include <algorithm>
#include <cmath>

#include "autoexposure/rig_mosaic.h"
#include "autoexposure/sim/scene_window.h"

namespace autoexposure::sim {

RigOracle::RigOracle(const std::shared_ptr<const SceneSource> &scene,
		     const std::vector<NormalizedRect> &views, int width, int height,
		     std::uint32_t first_seed, Algorithm algorithm, const ExposureLimits &limits,
		     int noise_frames, double focus)
	: algorithm_(algorithm), limits_(limits), noise_frames_(std::max(noise_frames, 1)),
	  focus_(focus)
{
	for (std::size_t c = 0; c < views.size(); c++)
		cameras_.push_back(std::make_unique<SimulatedCamera>(
			std::make_shared<SceneWindow>(scene, views[c]), width, height,
			first_seed + static_cast<std::uint32_t>(c)));
	if (std::unique_ptr<Controller> c = create_controller(algorithm, nullptr))
		goal_ = metric_goal(*c);
}

double RigOracle::metric(const ExposureSettings &s, int camera)
{
	const auto key = std::make_tuple(camera, s.exposure_us, s.gain_db);
	auto known = known_.find(key);
	if (known != known_.end())
		return known->second;
	double sum = 0.0;
	for (int k = 0; k < noise_frames_; k++) {
		RigMosaic mosaic;
		for (int c = 0; c < cameras(); c++)
			if (camera < 0 || c == camera)
				mosaic.add(this->camera(c).take(static_cast<std::uint64_t>(k), s), nullptr);
		sum += controller_metric(algorithm_, limits_, mosaic.view(), s, &mosaic.metering());
	}
	const double m = sum / noise_frames_;
	known_.emplace(key, m);
	return m;
}

ExposureSettings RigOracle::at(double ev_us) const
{
	ExposureSettings s;
	s.focus = focus_;
	s.exposure_us = std::min(ev_us, limits_.exposure_max_us);
	s.gain_db = std::min(limits_.gain_max_db, 20.0 * std::log10(ev_us / s.exposure_us));
	return s;
}

double RigOracle::oracle(int camera, int steps, double *best_metric)
{
	const double lo = std::log(20.0);
	const double hi = std::log(limits_.exposure_max_us * db_to_linear(limits_.gain_max_db));
	double best_ev = 0.0, best = 0.0;
	for (int i = 0; i <= steps; i++) {
		const double ev = std::exp(lo + (hi - lo) * i / std::max(steps, 1));
		const double m = metric(at(ev), camera);
		if (best_ev == 0.0 || goal_.score(m) > goal_.score(best)) {
			best_ev = ev;
			best = m;
		}
	}
	*best_metric = best;
	return best_ev;
}

double RigOracle::ratio(double m, double best) const
{
	if (goal_.kind == MetricGoal::Kind::Maximum)
		return best > 0.0 ? m / best : 0.0;
	return 1.0 - std::fabs(m - goal_.target) / goal_.target;
}

} /* namespace autoexposure::sim */
