/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* The pixel chain of the simulated camera against hand-computed values. */
#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "autoexposure/sim/response_curve.h"
#include "autoexposure/sim/sensor_model.h"

using namespace autoexposure;
using namespace autoexposure::sim;

namespace {

constexpr int kSamples = 1 << 16;

struct Stats {
	double mean = 0.0;
	double variance = 0.0;
	int min = 0;
	int max = 0;
};

/* Exposes kSamples pixels of one radiance and returns the code statistics. */
Stats expose_flat(const SensorModel &sensor, float radiance, const ExposureSettings &s,
		  std::uint32_t seed = 1, std::uint64_t frame = 0)
{
	std::vector<float> in(kSamples, radiance);
	std::vector<std::uint16_t> out(kSamples);
	sensor.expose(in.data(), kSamples, s, GaussianNoise(seed, frame), 0, out.data());

	Stats st;
	double sum = 0.0, sum_sq = 0.0;
	st.min = st.max = out[0];
	for (std::uint16_t v : out) {
		sum += v;
		sum_sq += double(v) * v;
		st.min = std::min<int>(st.min, v);
		st.max = std::max<int>(st.max, v);
	}
	st.mean = sum / kSamples;
	st.variance = sum_sq / kSamples - st.mean * st.mean;
	return st;
}

SensorModel make_sensor(int bit_depth, ResponseCurve response = ResponseCurve::Linear,
			double full_well_e = 10000.0, double read_noise_e = 5.0)
{
	SensorParameters p;
	p.bit_depth = bit_depth;
	p.response = response;
	p.full_well_e = full_well_e;
	p.read_noise_e = read_noise_e;
	SensorModel sensor;
	sensor.configure(p);
	return sensor;
}

ExposureSettings settings(double exposure_us, double gain_db = 0.0)
{
	ExposureSettings s;
	s.exposure_us = exposure_us;
	s.gain_db = gain_db;
	s.focus = 0.5;
	return s;
}

} /* namespace */

TEST(SensorModel, DefaultsPutMidGreyAtEighteenPercent)
{
	/* 0.18 · 1 e⁻/µs · 10 000 µs = 1800 e⁻ = 18 % of 10 000 e⁻. */
	SensorModel sensor = make_sensor(12);
	EXPECT_EQ(sensor.ideal_code(0.18, settings(10000.0)), std::lround(0.18 * 4095));
	Stats st = expose_flat(sensor, 0.18f, settings(10000.0));
	EXPECT_NEAR(st.mean, 0.18 * 4095, 0.5);
}

TEST(SensorModel, LinearMeanDoublesWithExposure)
{
	SensorModel sensor = make_sensor(12);
	Stats a = expose_flat(sensor, 0.18f, settings(5000.0));
	Stats b = expose_flat(sensor, 0.18f, settings(10000.0));
	Stats c = expose_flat(sensor, 0.18f, settings(20000.0));
	/* 900 e⁻, 1800 e⁻, 3600 e⁻ → 368.55, 737.1, 1474.2 codes. */
	EXPECT_NEAR(a.mean, 368.55, 0.5);
	EXPECT_NEAR(b.mean, 737.1, 0.5);
	EXPECT_NEAR(c.mean, 1474.2, 0.5);
	EXPECT_NEAR(c.mean / b.mean, 2.0, 0.002);
	EXPECT_NEAR(b.mean / a.mean, 2.0, 0.003);
}

TEST(SensorModel, GainInDecibels)
{
	SensorModel sensor = make_sensor(12);
	/* 20·log10(2) dB doubles, 20 dB multiplies by ten. */
	Stats base = expose_flat(sensor, 0.18f, settings(2000.0));
	Stats doubled = expose_flat(sensor, 0.18f, settings(2000.0, 20.0 * std::log10(2.0)));
	Stats tenfold = expose_flat(sensor, 0.18f, settings(1000.0, 20.0));
	EXPECT_NEAR(base.mean, 147.42, 0.3);
	EXPECT_NEAR(doubled.mean / base.mean, 2.0, 0.005);
	/* 180 e⁻ · 10 = 1800 e⁻ equivalent → 737.1 codes. */
	EXPECT_NEAR(tenfold.mean, 737.1, 1.0);
}

TEST(SensorModel, SaturatesAtFullWellAndAdcRange)
{
	SensorModel sensor = make_sensor(12);
	/* 18 000 e⁻ of signal overflow the 10 000 e⁻ well: every pixel at the top code. */
	Stats full = expose_flat(sensor, 0.18f, settings(100000.0));
	EXPECT_EQ(full.min, 4095);
	EXPECT_EQ(full.max, 4095);

	/* 9 900 e⁻ ± 100 e⁻: a sixth of the pixels reach the well, none exceed it. */
	Stats edge = expose_flat(sensor, 0.99f, settings(10000.0));
	EXPECT_EQ(edge.max, 4095);
	EXPECT_LT(edge.mean, 4095.0);
	EXPECT_GT(edge.mean, 0.98 * 4095);

	/* 6 000 e⁻ · 2 (6 dB) = 120 % of the ADC range: clipped by the ADC. */
	Stats adc = expose_flat(sensor, 0.6f, settings(10000.0, 20.0 * std::log10(2.0)));
	EXPECT_EQ(adc.min, 4095);
}

TEST(SensorModel, MaximumCodeFollowsBitDepth)
{
	for (int bits : { 8, 10, 12, 16 }) {
		SensorModel sensor = make_sensor(bits);
		const int max_code = (1 << bits) - 1;
		EXPECT_EQ(sensor.max_code(), max_code);
		Stats st = expose_flat(sensor, 1.0f, settings(1e6));
		EXPECT_EQ(st.min, max_code) << bits << " bits";
		EXPECT_EQ(st.max, max_code) << bits << " bits";
		EXPECT_EQ(sensor.ideal_code(1.0, settings(1e6)), max_code);
	}
}

TEST(SensorModel, NoiseVarianceIsShotPlusRead)
{
	SensorModel sensor = make_sensor(12);
	const double code_per_e = 4095.0 / 10000.0;

	/* 1000 e⁻: variance 1000 + 5² e⁻², plus 1/12 code² of quantisation. */
	Stats st = expose_flat(sensor, 0.1f, settings(10000.0));
	const double expected = (1000.0 + 25.0) * code_per_e * code_per_e + 1.0 / 12.0;
	EXPECT_NEAR(st.mean, 1000.0 * code_per_e, 0.3);
	EXPECT_NEAR(st.variance / expected, 1.0, 0.03);

	/* Read noise grows the variance: 40 e⁻ RMS over 400 e⁻ of shot noise. */
	SensorModel noisy = make_sensor(12, ResponseCurve::Linear, 10000.0, 40.0);
	Stats n = expose_flat(noisy, 0.04f, settings(10000.0));
	const double expected_noisy = (400.0 + 1600.0) * code_per_e * code_per_e + 1.0 / 12.0;
	EXPECT_NEAR(n.variance / expected_noisy, 1.0, 0.03);

	/* Gain scales the noise with the signal: 6 dB → 4 × the variance. */
	Stats g = expose_flat(sensor, 0.1f, settings(10000.0, 20.0 * std::log10(2.0)));
	EXPECT_NEAR(g.variance / (4.0 * (expected - 1.0 / 12.0) + 1.0 / 12.0), 1.0, 0.03);
}

TEST(SensorModel, NoiseIsDeterministicBySeedAndFrame)
{
	SensorModel sensor = make_sensor(12);
	std::vector<float> in(4096, 0.1f);
	std::vector<std::uint16_t> a(4096), b(4096), c(4096), d(4096);
	sensor.expose(in.data(), 4096, settings(10000.0), GaussianNoise(7, 3), 0, a.data());
	sensor.expose(in.data(), 4096, settings(10000.0), GaussianNoise(7, 3), 0, b.data());
	sensor.expose(in.data(), 4096, settings(10000.0), GaussianNoise(7, 4), 0, c.data());
	sensor.expose(in.data(), 4096, settings(10000.0), GaussianNoise(8, 3), 0, d.data());
	EXPECT_EQ(a, b);
	EXPECT_NE(a, c);
	EXPECT_NE(a, d);

	/* Rendering in pieces gives the same pixels as in one go. */
	std::vector<std::uint16_t> e(4096);
	sensor.expose(in.data(), 1000, settings(10000.0), GaussianNoise(7, 3), 0, e.data());
	sensor.expose(in.data() + 1000, 3096, settings(10000.0), GaussianNoise(7, 3), 1000,
		      e.data() + 1000);
	EXPECT_EQ(a, e);
}

TEST(ResponseCurve, KnownPoints)
{
	EXPECT_DOUBLE_EQ(apply_response(ResponseCurve::Linear, 0.18), 0.18);
	/* 0.18^(1/2.2) = 0.45865 */
	EXPECT_NEAR(apply_response(ResponseCurve::Gamma, 0.18), 0.45865, 1e-5);
	/* sRGB: 1.055 · 0.18^(1/2.4) − 0.055 = 0.46135; toe 12.92 · 0.002. */
	EXPECT_NEAR(apply_response(ResponseCurve::Srgb, 0.18), 0.46135, 1e-5);
	EXPECT_NEAR(apply_response(ResponseCurve::Srgb, 0.002), 0.02584, 1e-9);
	for (ResponseCurve c : { ResponseCurve::Linear, ResponseCurve::Gamma, ResponseCurve::Srgb }) {
		EXPECT_DOUBLE_EQ(apply_response(c, 0.0), 0.0);
		EXPECT_NEAR(apply_response(c, 1.0), 1.0, 1e-12);
		EXPECT_NEAR(apply_response(c, 2.0), 1.0, 1e-12) << "clipped";
	}
}

TEST(SensorModel, GammaAndSrgbCodesAtMidGrey)
{
	/* A huge well makes shot noise negligible: the codes are the curve's. */
	const double fw = 1e9;
	const auto s = settings(fw / 1.0); /* radiance 1 fills the well */
	SensorModel gamma8 = make_sensor(8, ResponseCurve::Gamma, fw, 0.0);
	Stats g = expose_flat(gamma8, 0.18f, s);
	EXPECT_NEAR(g.mean, 0.45865 * 255, 0.6); /* 116.96 */
	EXPECT_EQ(gamma8.ideal_code(0.18, s), 117);

	SensorModel srgb8 = make_sensor(8, ResponseCurve::Srgb, fw, 0.0);
	Stats r = expose_flat(srgb8, 0.18f, s);
	EXPECT_NEAR(r.mean, 0.46135 * 255, 0.6); /* 117.64 */
	EXPECT_EQ(srgb8.ideal_code(0.18, s), 118);
	Stats toe = expose_flat(srgb8, 0.002f, s);
	EXPECT_NEAR(toe.mean, 0.02584 * 255, 0.6); /* 6.59 */

	/* The 16-bit tone table stays within a couple of codes of the curve, even deep in the toe. */
	SensorModel gamma16 = make_sensor(16, ResponseCurve::Gamma, fw, 0.0);
	for (double v : { 1e-4, 0.01, 0.18, 0.7 }) {
		Stats st = expose_flat(gamma16, static_cast<float>(v), s);
		EXPECT_NEAR(st.mean, apply_response(ResponseCurve::Gamma, v) * 65535, 2.5) << v;
	}
}
