/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <vector>

#include "autoexposure/exposure_settings.h"
#include "autoexposure/sim/gaussian_noise.h"
#include "autoexposure/sim/response_curve.h"

namespace autoexposure::sim {

/**
 * Default electrons per µs per unit radiance: mid grey (0.18) at 10 000 µs
 * and 0 dB collects 1800 e⁻, 18 % of the default 10 000 e⁻ well.
 */
constexpr double kDefaultRadianceScale = 1.0;

struct SensorParameters {
	double full_well_e = 10000.0;  /**< electrons at saturation */
	double read_noise_e = 5.0;     /**< RMS electrons, added to shot noise */
	double radiance_scale = kDefaultRadianceScale; /**< e⁻ per µs per unit radiance */
	int bit_depth = 8;             /**< significant bits of the output code, 1..16 */
	ResponseCurve response = ResponseCurve::Linear;

	bool operator==(const SensorParameters &o) const
	{
		return full_well_e == o.full_well_e && read_noise_e == o.read_noise_e &&
		       radiance_scale == o.radiance_scale && bit_depth == o.bit_depth &&
		       response == o.response;
	}
	bool operator!=(const SensorParameters &o) const { return !(*this == o); }
};

/**
 * The pixel chain of the simulated camera, per sample:
 *   electrons = radiance · radiance_scale · exposure_us
 *   + N(0,1) · √(electrons + read_noise²)   (shot + read noise, Gaussian)
 *   clipped to [0, full_well]                (saturation)
 *   · 10^(gain_db/20) / full_well, clipped to [0,1]  (gain, ADC range)
 *   → response curve → round to 0..2^bit_depth − 1.
 */
class SensorModel
{
public:
	SensorModel();

	/** Rebuilds the tone table only when the response or bit depth change. */
	void configure(const SensorParameters &params);
	const SensorParameters &parameters() const { return params_; }
	int max_code() const { return max_code_; }

	/** The code of @p radiance without noise (rounded, clipped). */
	int ideal_code(double radiance, const ExposureSettings &settings) const;

	/**
	 * Turns @p count radiance samples into codes; sample k uses
	 * noise(first_index + k), so rows can be rendered in any order.
	 */
	void expose(const float *radiance, int count,
		    const ExposureSettings &settings, const GaussianNoise &noise,
		    std::uint64_t first_index, std::uint8_t *out) const;
	void expose(const float *radiance, int count,
		    const ExposureSettings &settings, const GaussianNoise &noise,
		    std::uint64_t first_index, std::uint16_t *out) const;

private:
	template<typename Code>
	void expose_impl(const float *radiance, int count,
			 const ExposureSettings &settings,
			 const GaussianNoise &noise, std::uint64_t first_index,
			 Code *out) const;
	/** Signal in [0,1] to code, continuous (rounding is the caller's). */
	float to_code(float v) const;

	SensorParameters params_;
	int max_code_ = 255;
	/** Tone curve sampled at kToneSteps + 1 points, in codes; empty when linear. */
	std::vector<float> tone_;
};

} /* namespace autoexposure::sim */
