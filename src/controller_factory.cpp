/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Algorithm names and the controller of each (declared in controller.h). */
#include "autoexposure/controller.h"

#include "autoexposure/detection_focus_controller.h"
#include "autoexposure/gamma_controller.h"
#include "autoexposure/gradient_ascent_controller.h"
#include "autoexposure/mean_controller.h"
#include "autoexposure/noise_aware_controller.h"
#include "autoexposure/particle_filter_controller.h"
#include "autoexposure/sweep_controller.h"

namespace autoexposure {

const char *algorithm_name(Algorithm algorithm)
{
	switch (algorithm) {
	case Algorithm::Mean:
		return "mean";
	case Algorithm::DetectionFocus:
		return "detection-focus";
	case Algorithm::GammaLinear:
		return "gamma-linear";
	case Algorithm::GammaNonlinear:
		return "gamma-nonlinear";
	case Algorithm::GradientAscent:
		return "gradient-ascent";
	case Algorithm::NoiseAware:
		return "noise-aware";
	case Algorithm::ParticleFilter:
		return "particle-filter";
	case Algorithm::Sweep:
		return "sweep";
	case Algorithm::Off:
		return "off";
	}
	return "off";
}

std::unique_ptr<Controller> create_controller(Algorithm algorithm, std::string *error)
{
	switch (algorithm) {
	case Algorithm::Mean:
		return std::make_unique<MeanController>();
	case Algorithm::DetectionFocus:
		return std::make_unique<DetectionFocusController>();
	case Algorithm::GammaLinear:
		return std::make_unique<GammaController>(GammaController::Update::Linear);
	case Algorithm::GammaNonlinear:
		return std::make_unique<GammaController>(GammaController::Update::Nonlinear);
	case Algorithm::GradientAscent:
		return std::make_unique<GradientAscentController>();
	case Algorithm::NoiseAware:
		return std::make_unique<NoiseAwareController>();
	case Algorithm::ParticleFilter:
		return std::make_unique<ParticleFilterController>();
	case Algorithm::Sweep:
		return std::make_unique<SweepController>();
	case Algorithm::Off:
		if (error)
			*error = "algorithm \"off\" drives nothing";
		return nullptr;
	default:
		if (error)
			*error = std::string("algorithm \"") + algorithm_name(algorithm) +
				 "\" is not implemented; available: mean, detection-focus, "
				 "gamma-linear, gamma-nonlinear, gradient-ascent, noise-aware, "
				 "particle-filter, sweep, off";
		return nullptr;
	}
}

} /* namespace autoexposure */
