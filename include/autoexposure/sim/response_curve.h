/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <string>

namespace autoexposure::sim {

/** The camera's tone curve, applied to the normalised signal before the ADC. */
enum class ResponseCurve {
	Linear, /**< code ∝ signal: what metering and CRF-free controllers assume */
	Gamma,  /**< signal^(1/2.2) */
	Srgb,   /**< the IEC 61966-2-1 curve: linear toe, then 1.055·v^(1/2.4) − 0.055 */
};

/** Maps a normalised signal @p v in [0,1] through @p curve; result in [0,1]. */
double apply_response(ResponseCurve curve, double v);

const char *response_curve_name(ResponseCurve curve);

} /* namespace autoexposure::sim */
