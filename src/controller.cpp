/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/controller.h"

#include "autoexposure/detection_focus_controller.h"
#include "autoexposure/gamma_controller.h"
#include "autoexposure/gradient_ascent_controller.h"
#include "autoexposure/mean_controller.h"
#include "autoexposure/noise_aware_controller.h"

namespace autoexposure {

const char *controller_state_name(ControllerState state)
{
	switch (state) {
	case ControllerState::Searching:
		return "searching";
	case ControllerState::Converged:
		return "converged";
	case ControllerState::Locked:
		return "locked";
	case ControllerState::Probing:
		return "probing";
	}
	return "searching";
}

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
	case Algorithm::Off:
		if (error)
			*error = "algorithm \"off\" drives nothing";
		return nullptr;
	default:
		if (error)
			*error = std::string("algorithm \"") + algorithm_name(algorithm) +
				 "\" is not implemented yet; available: mean, gamma-linear, "
				 "gamma-nonlinear, gradient-ascent, noise-aware, off";
		return nullptr;
	}
}

} /* namespace autoexposure */
