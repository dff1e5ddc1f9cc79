/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/sensor_model.h"

#include <algorithm>
#include <cmath>

namespace autoexposure::sim {

namespace {

/*
 * The tone table is indexed by √signal: dense where gamma and sRGB are
 * steep, so linear interpolation stays within about a code even at 16 bits.
 */
constexpr int kToneSteps = 4096;

/* Work in chunks small enough for the stack, large enough to vectorise. */
constexpr int kChunk = 256;

} /* namespace */

SensorModel::SensorModel()
{
	configure(params_);
}

void SensorModel::configure(const SensorParameters &params)
{
	SensorParameters p = params;
	p.bit_depth = std::min(16, std::max(1, params.bit_depth));
	const bool linear = p.response == ResponseCurve::Linear;
	const bool same_tone = p.response == params_.response &&
			       p.bit_depth == params_.bit_depth &&
			       tone_.empty() == linear;
	params_ = p;
	max_code_ = (1 << p.bit_depth) - 1;
	if (same_tone)
		return;

	tone_.clear();
	if (linear)
		return;
	tone_.resize(kToneSteps + 1);
	for (int i = 0; i <= kToneSteps; i++) {
		double u = static_cast<double>(i) / kToneSteps;
		tone_[i] = static_cast<float>(apply_response(p.response, u * u) * max_code_);
	}
}

int SensorModel::ideal_code(double radiance, const ExposureSettings &settings) const
{
	double e = std::max(0.0, radiance) * params_.radiance_scale * settings.exposure_us;
	e = std::min(e, params_.full_well_e);
	double v = std::min(1.0, e * db_to_linear(settings.gain_db) / params_.full_well_e);
	return static_cast<int>(std::lround(apply_response(params_.response, v) * max_code_));
}

inline float SensorModel::to_code(float v) const
{
	float x = std::sqrt(v) * kToneSteps;
	int i = std::min(static_cast<int>(x), kToneSteps - 1);
	float frac = x - static_cast<float>(i);
	return tone_[i] + frac * (tone_[i + 1] - tone_[i]);
}

template<typename Code>
void SensorModel::expose_impl(const float *radiance, int count,
			      const ExposureSettings &settings,
			      const GaussianNoise &noise, std::uint64_t first_index,
			      Code *out) const
{
	const float e_per_radiance =
		static_cast<float>(params_.radiance_scale * settings.exposure_us);
	const float read_var = static_cast<float>(params_.read_noise_e * params_.read_noise_e);
	const float full_well = static_cast<float>(params_.full_well_e);
	const float to_signal =
		static_cast<float>(db_to_linear(settings.gain_db) / params_.full_well_e);
	const float max_code = static_cast<float>(max_code_);
	float buf[kChunk];

	for (int begin = 0; begin < count; begin += kChunk) {
		const int n = std::min(kChunk, count - begin);
		const float *in = radiance + begin;
		Code *dst = out + begin;
		const std::uint64_t index = first_index + static_cast<std::uint64_t>(begin);

		/* Separate loops so the arithmetic ones vectorise around the gather. */
		/* Written so that NaN and negative radiance count as no light. */
		for (int i = 0; i < n; i++)
			buf[i] = (in[i] > 0.0f ? in[i] : 0.0f) * e_per_radiance;
		for (int i = 0; i < n; i++)
			buf[i] += noise(index + i) * std::sqrt(buf[i] + read_var);
		for (int i = 0; i < n; i++)
			buf[i] = std::min(1.0f, std::min(std::max(buf[i], 0.0f), full_well) * to_signal);

		if (tone_.empty()) {
			for (int i = 0; i < n; i++)
				dst[i] = static_cast<Code>(buf[i] * max_code + 0.5f);
		} else {
			for (int i = 0; i < n; i++)
				dst[i] = static_cast<Code>(to_code(buf[i]) + 0.5f);
		}
	}
}

void SensorModel::expose(const float *radiance, int count,
			 const ExposureSettings &settings, const GaussianNoise &noise,
			 std::uint64_t first_index, std::uint8_t *out) const
{
	expose_impl(radiance, count, settings, noise, first_index, out);
}

void SensorModel::expose(const float *radiance, int count,
			 const ExposureSettings &settings, const GaussianNoise &noise,
			 std::uint64_t first_index, std::uint16_t *out) const
{
	expose_impl(radiance, count, settings, noise, first_index, out);
}

} /* namespace autoexposure::sim */
