/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/response_curve.h"

#include <algorithm>
#include <cmath>

namespace autoexposure::sim {

double apply_response(ResponseCurve curve, double v)
{
	v = std::min(1.0, std::max(0.0, v));
	switch (curve) {
	case ResponseCurve::Linear:
		return v;
	case ResponseCurve::Gamma:
		return std::pow(v, 1.0 / 2.2);
	case ResponseCurve::Srgb:
		return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
	}
	return v;
}

const char *response_curve_name(ResponseCurve curve)
{
	switch (curve) {
	case ResponseCurve::Linear:
		return "linear";
	case ResponseCurve::Gamma:
		return "gamma";
	case ResponseCurve::Srgb:
		return "srgb";
	}
	return "unknown";
}

} /* namespace autoexposure::sim */
