/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* The inverse camera response g: built-ins, file format, calibration. */
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "autoexposure/camera_response.h"
#include "autoexposure/sim/frame_renderer.h"
#include "autoexposure/sim/procedural_room_scene.h"
#include "autoexposure/sim/response_curve.h"

using namespace autoexposure;

namespace {

std::string temp_path(const std::string &name)
{
	const char *dir = std::getenv("TMPDIR");
	return std::string(dir && *dir ? dir : "/tmp") + "/ae_test_crf_" + name;
}

bool parse_text(const std::string &text, CameraResponse *out, std::string *error)
{
	std::istringstream in(text);
	return CameraResponse::parse(in, "test.crf", out, error);
}

/* A valid file body of n samples of the linear curve. */
std::string linear_body(int n)
{
	std::ostringstream s;
	s << "samples " << n << "\n";
	for (int j = 1; j <= n; j++)
		s << static_cast<double>(j) / n << " " << std::log(static_cast<double>(j) / n) << "\n";
	return s.str();
}

const std::string kHeader = std::string(CameraResponse::kFileHeader) + "\n";

/* Exposures from @p from_us to @p to_us, equal steps in stops. */
std::vector<double> geometric(int exposures, double from_us, double to_us)
{
	std::vector<double> t(exposures);
	for (int k = 0; k < exposures; k++)
		t[k] = from_us * std::pow(to_us / from_us, static_cast<double>(k) / (exposures - 1));
	return t;
}

/* Renders an exposure sweep with the simulator core (procedural room, noise on). */
std::vector<SweepImage> render_sweep(sim::ResponseCurve curve, const std::vector<double> &exposures,
				     sim::OutputFormat format = sim::OutputFormat::Gray8,
				     int bit_depth = 8)
{
	sim::FrameRenderer r(std::make_shared<sim::ProceduralRoomScene>());
	r.set_format({ format, 320, 240 });
	sim::SensorParameters p;
	p.response = curve;
	p.bit_depth = bit_depth;
	r.set_sensor(p);
	r.set_seed(7);
	std::vector<SweepImage> sweep;
	const std::ptrdiff_t stride = static_cast<std::ptrdiff_t>(r.row_bytes());
	std::vector<std::uint8_t> data(stride * 240);
	for (std::size_t k = 0; k < exposures.size(); k++) {
		sim::FrameRequest req;
		req.index = static_cast<std::uint64_t>(k);
		req.time_s = k / 30.0;
		req.settings.exposure_us = exposures[k];
		r.render(req, data.data(), stride);
		ImageView view = format == sim::OutputFormat::Gray16
			? ImageView::gray16(data.data(), 320, 240, stride, bit_depth)
			: ImageView::gray8(data.data(), 320, 240, stride);
		sweep.push_back({ luma_from_view(view), req.settings.exposure_us });
	}
	return sweep;
}

CameraResponse truth(sim::ResponseCurve curve)
{
	CameraResponse r;
	std::string error;
	EXPECT_TRUE(CameraResponse::builtin(sim::response_curve_name(curve), &r, &error)) << error;
	return r;
}

/* Largest relative error of g′ over [lo, hi]. */
double g_prime_error(const CameraResponse &a, const CameraResponse &b, double lo, double hi)
{
	double worst = 0.0;
	for (int k = 0; k <= 200; k++) {
		const double c = lo + (hi - lo) * k / 200.0;
		worst = std::max(worst, std::fabs(a.g_prime(c) / b.g_prime(c) - 1.0));
	}
	return worst;
}

} /* namespace */

/* ---- built-ins --------------------------------------------------------- */

TEST(CameraResponse, BuiltinsAtKnownPoints)
{
	const CameraResponse lin = CameraResponse::linear();
	const CameraResponse gam = CameraResponse::gamma();
	const CameraResponse srgb = CameraResponse::srgb();
	EXPECT_EQ(lin.name(), "linear");
	EXPECT_EQ(gam.name(), "gamma");
	EXPECT_EQ(srgb.name(), "srgb");

	EXPECT_NEAR(lin.g(0.5), std::log(0.5), 1e-12);
	EXPECT_NEAR(lin.g(1.0), 0.0, 1e-12);
	EXPECT_NEAR(lin.g(0.25), std::log(0.25), 1e-12);
	EXPECT_NEAR(gam.g(0.5), 2.2 * std::log(0.5), 1e-12);
	EXPECT_NEAR(gam.g(1.0), 0.0, 1e-12);
	EXPECT_NEAR(gam.g(0.25), 2.2 * std::log(0.25), 1e-12);
	/* sRGB: 0.5 is on the power branch, 0.03125 on the linear toe. */
	EXPECT_NEAR(srgb.g(0.5), 2.4 * std::log(0.555 / 1.055), 1e-12);
	EXPECT_NEAR(srgb.g(0.03125), std::log(0.03125 / 12.92), 1e-12);
	EXPECT_NEAR(srgb.g(1.0), 0.0, 1e-12);
	/* Between samples: linear interpolation, close to the curve. */
	EXPECT_NEAR(lin.g(0.3), std::log(0.3), 1e-5);
	EXPECT_NEAR(gam.g(0.7), 2.2 * std::log(0.7), 1e-5);

	CameraResponse d;
	std::string error;
	ASSERT_TRUE(CameraResponse::builtin("builtin:default", &d, &error)) << error;
	EXPECT_EQ(d.codes(), lin.codes());
	EXPECT_EQ(d.log_exposures(), lin.log_exposures());
	ASSERT_TRUE(CameraResponse::open("builtin:gamma", &d, &error)) << error;
	EXPECT_EQ(d.log_exposures(), gam.log_exposures());
	EXPECT_FALSE(CameraResponse::builtin("builtin:log", &d, &error));
	EXPECT_NE(error.find("unknown built-in"), std::string::npos) << error;
	/* A default-constructed response is the simulator's default. */
	EXPECT_EQ(CameraResponse().log_exposures(), lin.log_exposures());
}

TEST(CameraResponse, BuiltinsInvertTheSimulatorsCurves)
{
	const sim::ResponseCurve curves[] = { sim::ResponseCurve::Linear,
					      sim::ResponseCurve::Gamma,
					      sim::ResponseCurve::Srgb };
	for (sim::ResponseCurve curve : curves) {
		const CameraResponse r = truth(curve);
		for (double v = 0.002; v <= 1.0; v *= 1.37) {
			const double code = sim::apply_response(curve, v);
			/* Chord error of linear interpolation: h² |g″| / 8, g″ ≤ 2.4 / I². */
			const double h = 1.0 / CameraResponse::kBuiltinSamples;
			EXPECT_NEAR(r.g(code), std::log(v), 0.3 * (h / code) * (h / code) + 1e-9)
				<< sim::response_curve_name(curve) << " v " << v;
		}
	}
}

TEST(CameraResponse, DerivativeByHand)
{
	const CameraResponse lin = CameraResponse::linear();
	const CameraResponse gam = CameraResponse::gamma();
	const CameraResponse srgb = CameraResponse::srgb();
	/* g′ = 1/I, 2.2/I, 2.4/(I + 0.055) (power branch), 1/I (toe). */
	for (double c : { 0.1, 0.25, 0.5, 0.73, 0.9 }) {
		EXPECT_NEAR(lin.g_prime(c), 1.0 / c, 1e-4 / c) << c;
		EXPECT_NEAR(gam.g_prime(c), 2.2 / c, 2.2e-4 / c) << c;
		EXPECT_NEAR(srgb.g_prime(c), 2.4 / (c + 0.055), 1e-4 / c) << c;
	}
	EXPECT_NEAR(srgb.g_prime(0.02), 1.0 / 0.02, 0.01 / 0.02);

	/* Outside the samples g′ is held, g continues straight: finite, > 0. */
	for (const CameraResponse *r : { &lin, &gam, &srgb }) {
		for (double c : { -0.5, 0.0, 1e-6, 1.0, 1.5 }) {
			EXPECT_TRUE(std::isfinite(r->g(c))) << r->name() << " " << c;
			EXPECT_TRUE(std::isfinite(r->g_prime(c))) << r->name() << " " << c;
			EXPECT_GT(r->g_prime(c), 0.0) << r->name() << " " << c;
		}
		EXPECT_EQ(r->g_prime(0.0), r->g_prime(r->valid_min()));
		EXPECT_EQ(r->g_prime(-1.0), r->g_prime(r->valid_min()));
		EXPECT_EQ(r->g_prime(2.0), r->g_prime(r->valid_max()));
		EXPECT_NEAR(r->g(0.0), r->g(r->valid_min()) - r->valid_min() * r->g_prime(0.0),
			    1e-9);
		EXPECT_LT(r->g(0.0), r->g(r->valid_min()));
		EXPECT_TRUE(std::isnan(r->g(NAN)));
	}
	EXPECT_DOUBLE_EQ(lin.valid_min(), 1.0 / CameraResponse::kBuiltinSamples);
	EXPECT_DOUBLE_EQ(lin.valid_max(), 1.0);

	/* A lookup table for 8-bit luma. */
	std::vector<float> t = gam.g_prime_table(256);
	ASSERT_EQ(t.size(), 256u);
	EXPECT_NEAR(t[128], 2.2 / (128.0 / 255.0), 1e-3);
	EXPECT_FLOAT_EQ(t[0], static_cast<float>(gam.g_prime(gam.valid_min())));
	EXPECT_FLOAT_EQ(t[255], static_cast<float>(gam.g_prime(1.0)));
}

TEST(CameraResponse, NonUniformSamples)
{
	/* g = ln I on codes spaced geometrically: interpolation must find the segment. */
	std::vector<double> c, g;
	for (double v = 0.01; v < 1.0; v *= 1.1) {
		c.push_back(v);
		g.push_back(std::log(v));
	}
	CameraResponse r;
	std::string error;
	ASSERT_TRUE(CameraResponse::from_samples(c, g, &r, &error)) << error;
	for (double v : { 0.011, 0.05, 0.2, 0.5, 0.9 })
		EXPECT_NEAR(r.g(v), std::log(v), 3e-3) << v;
	EXPECT_NEAR(r.g_prime(0.5), 2.0, 0.02);
	/* Anchoring shifts g only. */
	CameraResponse a = r.anchored(0.5, 1.0);
	EXPECT_NEAR(a.g(0.5), 1.0, 1e-12);
	EXPECT_DOUBLE_EQ(a.g_prime(0.3), r.g_prime(0.3));
}

/* ---- file format ------------------------------------------------------- */

TEST(CameraResponse, FileRoundTrip)
{
	for (const CameraResponse &r : { CameraResponse::linear(), CameraResponse::gamma(2.2, 300),
					 CameraResponse::srgb() }) {
		const std::string path = temp_path("roundtrip_" + r.name() + ".crf");
		std::string error;
		ASSERT_TRUE(r.save(path, &error)) << error;
		CameraResponse back;
		ASSERT_TRUE(CameraResponse::load(path, &back, &error)) << error;
		EXPECT_EQ(back.codes(), r.codes()) << r.name();
		EXPECT_EQ(back.log_exposures(), r.log_exposures()) << r.name();
		EXPECT_EQ(back.name(), path);
		for (double c : { 0.0, 0.003, 0.1, 0.5, 0.77, 1.0 }) {
			EXPECT_EQ(back.g(c), r.g(c)) << r.name() << " " << c;
			EXPECT_EQ(back.g_prime(c), r.g_prime(c)) << r.name() << " " << c;
		}
		CameraResponse opened;
		ASSERT_TRUE(CameraResponse::open(path, &opened, &error)) << error;
		EXPECT_EQ(opened.log_exposures(), r.log_exposures());
		std::remove(path.c_str());
	}
}

TEST(CameraResponse, FileFormatIsAsDocumented)
{
	std::ostringstream s;
	CameraResponse::gamma(2.2, 8).write(s, "made by a test");
	const std::string text = s.str();
	EXPECT_EQ(text.rfind(kHeader, 0), 0u) << text;
	EXPECT_NE(text.find("\n# made by a test\n"), std::string::npos) << text;
	EXPECT_NE(text.find("\nsamples 8\n"), std::string::npos) << text;
	EXPECT_NE(text.find("\n0.5 -1.5249237972318797\n"), std::string::npos) << text;

	/* Comments and blank lines anywhere after the header, CRLF line ends. */
	CameraResponse r;
	std::string error;
	std::string body = linear_body(10);
	std::string crlf;
	for (char ch : kHeader + "# comment\n\n" + body.substr(0, 11) + "# mid\n\n" + body.substr(11))
		crlf += ch == '\n' ? std::string("\r\n") : std::string(1, ch);
	ASSERT_TRUE(parse_text(crlf, &r, &error)) << error;
	EXPECT_EQ(r.size(), 10);
	EXPECT_NEAR(r.g(0.5), std::log(0.5), 1e-6);
}

TEST(CameraResponse, LoaderErrors)
{
	CameraResponse r;
	std::string error;
	auto fails = [&](const std::string &text, const std::string &expect) {
		error.clear();
		EXPECT_FALSE(parse_text(text, &r, &error)) << text;
		EXPECT_NE(error.find(expect), std::string::npos)
			<< "expected '" << expect << "' in: " << error;
	};

	/* Missing file. */
	EXPECT_FALSE(CameraResponse::load(temp_path("does_not_exist.crf"), &r, &error));
	EXPECT_NE(error.find("cannot open"), std::string::npos) << error;
	EXPECT_NE(error.find("No such file"), std::string::npos) << error;
	EXPECT_FALSE(CameraResponse::open(temp_path("does_not_exist.crf"), &r, &error));

	/* Header. */
	fails("", "empty file");
	fails("# autoexposure camera response v2\n" + linear_body(10), "test.crf:1: wrong header");
	fails("samples 10\n", "wrong header");
	fails("I g\n" + linear_body(10), "wrong header");

	/* Sample count. */
	fails(kHeader, "no 'samples N'");
	fails(kHeader + "count 10\n", "test.crf:2: expected 'samples N'");
	fails(kHeader + "samples ten\n", "expected 'samples N'");
	fails(kHeader + "samples 10.5\n", "expected 'samples N'");
	fails(kHeader + linear_body(4), "test.crf:2: too few samples: 4 (at least 8)");
	fails(kHeader + "samples 2000000\n", "too many samples");
	std::string body = linear_body(10);
	fails(kHeader + body.substr(0, body.rfind("1 0\n")), "too few samples: the file ends after 9 of the 10");
	fails(kHeader + body + "1.1 0.1\n", "test.crf:13: more samples than the 10 declared");

	/* Sample lines. */
	fails(kHeader + "samples 8\n0.1 -2.3 7\n", "test.crf:3: expected two numbers");
	fails(kHeader + "samples 8\n0.1\n", "expected two numbers");
	fails(kHeader + "samples 8\n0,1 -2.3\n", "expected two numbers");

	auto with_line = [&](int index, const std::string &line) {
		std::ostringstream s;
		s << kHeader << "samples 10\n";
		for (int j = 1; j <= 10; j++) {
			if (j - 1 == index)
				s << line << "\n";
			else
				s << j / 10.0 << " " << std::log(j / 10.0) << "\n";
		}
		return s.str();
	};
	fails(with_line(3, "nan -1"), "test.crf:6: non-finite value");
	fails(with_line(3, "0.4 inf"), "test.crf:6: non-finite value");
	fails(with_line(3, "0.4 -inf"), "non-finite value");
	fails(with_line(3, "0.25 -1.3"), "test.crf:6: I not ascending");
	fails(with_line(3, "0.3 -1.0"), "test.crf:6: I not ascending");
	fails(with_line(3, "0.4 -1.7"), "test.crf:6: g not increasing");
	fails(with_line(3, "0.4 -0.1"), "test.crf:7: g not increasing");
	fails(with_line(9, "1.5 0"), "test.crf:12: code I = 1.5 outside [0, 1]");
	fails(with_line(0, "-0.1 -3"), "outside [0, 1]");
	/* Slopes that would make g′ infinite or 0 (found by fuzz_camera_response:
	 * corpus/camera_response/regress-extreme-slopes). */
	fails(with_line(3, "0.4 1e300"), "test.crf:6: slope of g");
	fails(kHeader + "samples 8\n0 -1e308\n0.25 1\n0.5 2\n0.6 3\n0.7 4\n0.8 5\n0.9 6\n1 1e308\n",
	      "test.crf:4: slope of g");

	/* The same checks guard from_samples(). */
	EXPECT_FALSE(CameraResponse::from_samples({ 0.1, 0.2 }, { -2, -1 }, &r, &error));
	EXPECT_NE(error.find("too few samples"), std::string::npos) << error;
	EXPECT_FALSE(CameraResponse::from_samples({ 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8 },
						  { 1, 2, 3, 4, 4, 6, 7, 8 }, &r, &error));
	EXPECT_NE(error.find("sample 4: g not increasing"), std::string::npos) << error;
	EXPECT_FALSE(CameraResponse::from_samples({ 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8 },
						  { 0, 1e-310, 2e-310, 3e-310, 4e-310, 5e-310, 6e-310, 7e-310 },
						  &r, &error));
	EXPECT_NE(error.find("sample 1: slope of g"), std::string::npos) << error;

	/* A failed load leaves the output alone. */
	CameraResponse keep = CameraResponse::gamma();
	EXPECT_FALSE(parse_text(kHeader + linear_body(3), &keep, &error));
	EXPECT_EQ(keep.name(), "gamma");
}

/* ---- calibration ------------------------------------------------------- */

TEST(CameraResponseCalibration, RecoversTheSimulatorsCurves)
{
	/* 12 exposures over 8 stops, noise on, 8-bit (ALGORITHMS.md §5, issue 3). */
	const sim::ResponseCurve curves[] = { sim::ResponseCurve::Linear,
					      sim::ResponseCurve::Gamma,
					      sim::ResponseCurve::Srgb };
	for (sim::ResponseCurve curve : curves) {
		const char *name = sim::response_curve_name(curve);
		std::vector<SweepImage> sweep = render_sweep(curve, geometric(12, 625.0, 160000.0));
		CalibrationResult result;
		std::string error;
		ASSERT_TRUE(calibrate_response(sweep, CalibrationOptions(), &result, &error))
			<< name << ": " << error;
		const CameraResponse &got = result.response;
		const CameraResponse want = truth(curve);
		const double err = response_distance(got, want, 0.05, 0.95);
		const double dg = g_prime_error(got, want, 0.1, 0.9);
		std::printf("calibration %-6s: max error %.3f %% of range (0.05..0.95), "
			    "g' max rel. error %.1f %% (0.1..0.9), valid %.3f..%.3f, "
			    "%d pixels, %d samples, rms %.4f codes\n",
			    name, 100.0 * err, 100.0 * dg, got.valid_min(), got.valid_max(),
			    result.pixels_used, result.samples_used, result.rms_code);
		EXPECT_LE(err, 0.02) << name;
		EXPECT_LE(dg, 0.10) << name;
		/* Gamma's darkest codes sit in the noise floor: the fit may leave them out. */
		EXPECT_LE(got.valid_min(), 0.1) << name;
		EXPECT_GE(got.valid_max(), 0.95) << name;
		/* Anchor: g(0.5) = ln 0.5. */
		EXPECT_NEAR(got.g(0.5), std::log(0.5), 1e-9) << name;
		for (double c = 0.0; c <= 1.0; c += 0.01)
			EXPECT_GT(got.g_prime(c), 0.0) << name << " " << c;
		/*
		 * The check can fail: the other curves are off in g′ (gamma and
		 * sRGB differ by under 1 % of range in X, but by over 25 % in g′).
		 */
		for (sim::ResponseCurve other : curves) {
			if (other == curve)
				continue;
			const double other_err = response_distance(got, truth(other));
			const double other_dg = g_prime_error(got, truth(other), 0.1, 0.9);
			std::printf("  vs %-6s: %.3f %% of range, g' %.1f %%\n",
				    sim::response_curve_name(other), 100.0 * other_err,
				    100.0 * other_dg);
			EXPECT_GT(other_dg, 0.25) << name << " vs " << sim::response_curve_name(other);
			if (curve == sim::ResponseCurve::Linear || other == sim::ResponseCurve::Linear) {
				EXPECT_GT(other_err, 0.05) << name << " vs " << sim::response_curve_name(other);
			}
		}
	}
}

TEST(CameraResponseCalibration, SixteenBitSweepInAnyOrder)
{
	std::vector<SweepImage> sweep = render_sweep(sim::ResponseCurve::Gamma,
						     geometric(12, 625.0, 160000.0),
						     sim::OutputFormat::Gray16, 12);
	std::swap(sweep[0], sweep[7]);
	std::swap(sweep[3], sweep[11]);
	CalibrationResult result;
	std::string error;
	ASSERT_TRUE(calibrate_response(sweep, CalibrationOptions(), &result, &error)) << error;
	const double err = response_distance(result.response, CameraResponse::gamma());
	std::printf("calibration gamma 12-bit, shuffled: max error %.3f %% of range\n",
		    100.0 * err);
	EXPECT_LE(err, 0.02);
}

TEST(CameraResponseCalibration, InputErrors)
{
	std::vector<SweepImage> sweep =
		render_sweep(sim::ResponseCurve::Linear, geometric(4, 2000.0, 20000.0));
	CalibrationResult result;
	std::string error;
	auto fails = [&](const std::vector<SweepImage> &s, const std::string &expect,
			 const CalibrationOptions &o = CalibrationOptions()) {
		error.clear();
		EXPECT_FALSE(calibrate_response(s, o, &result, &error));
		EXPECT_NE(error.find(expect), std::string::npos)
			<< "expected '" << expect << "' in: " << error;
	};
	fails({}, "at least 3 images, got 0");
	fails({ sweep[0], sweep[1] }, "at least 3 images, got 2");

	std::vector<SweepImage> s = sweep;
	s[2].exposure = s[0].exposure;
	fails(s, "images 0 and 2 have the same exposure");
	s = sweep;
	s[1].exposure = 0.0;
	fails(s, "image 1: exposure 0 is not a positive");
	s[1].exposure = -5.0;
	fails(s, "image 1: exposure -5 is not a positive");
	s[1].exposure = NAN;
	fails(s, "not a positive finite");
	s = sweep;
	s[3].luma = s[3].luma(cv::Rect(0, 0, 100, 100)).clone();
	fails(s, "image 3 is 100x100, image 0 is 320x240");
	s = sweep;
	s[2].luma = cv::Mat();
	fails(s, "image 2: empty");

	/* The sweep's span and steps. */
	fails(render_sweep(sim::ResponseCurve::Linear, geometric(6, 5000.0, 10000.0)),
	      "the sweep spans only 1 stops (at least 2 needed)");
	fails(render_sweep(sim::ResponseCurve::Linear, { 625.0, 1250.0, 2500.0, 20000.0, 40000.0 }),
	      "exposures up to 3 stops apart (at most 2.5)");
	fails(render_sweep(sim::ResponseCurve::Linear, geometric(5, 625.0, 160000.0)),
	      "all exposures are 2 stops apart");
	/* Too dark: the codes never get bright. */
	fails(render_sweep(sim::ResponseCurve::Linear, geometric(12, 10.0, 200.0)),
	      "they must reach below 0.2 and above 0.8: extend the sweep to longer exposures");

	/* All black: nothing unclipped. */
	s = sweep;
	for (SweepImage &im : s)
		im.luma = cv::Mat::zeros(240, 320, CV_32FC1);
	fails(s, "too few usable pixels: 0");

	CalibrationOptions o;
	o.degree = 1;
	fails(sweep, "degree 1 outside", o);
	o = CalibrationOptions();
	o.clip_low = 0.9;
	o.clip_high = 0.1;
	fails(sweep, "clip limits", o);

	/* Scaled luma of a float image and of a view agree. */
	std::vector<std::uint16_t> words = { 0, 4095, 2048, 1 };
	cv::Mat m = luma_from_view(ImageView::gray16(words.data(), 2, 2, 4, 12));
	ASSERT_EQ(m.type(), CV_32FC1);
	EXPECT_FLOAT_EQ(m.at<float>(0, 1), 1.0f);
	EXPECT_FLOAT_EQ(m.at<float>(1, 0), 2048.0f / 4095.0f);
	EXPECT_TRUE(luma_from_view(ImageView()).empty());
}

TEST(CameraResponseCalibration, CoarseUnequalStepsAndTheThesisBasis)
{
	/* 5 exposures over 8 stops, steps 2.5, 1.5, 2.5, 1.5: unequal, so well posed. */
	const std::vector<double> coarse = { 625.0, 3535.5, 10000.0, 56568.5, 160000.0 };
	std::vector<SweepImage> sweep = render_sweep(sim::ResponseCurve::Linear, coarse);
	CalibrationResult result;
	std::string error;
	ASSERT_TRUE(calibrate_response(sweep, CalibrationOptions(), &result, &error)) << error;
	double err = response_distance(result.response, CameraResponse::linear());
	std::printf("calibration linear, 5 unequal steps: max error %.3f %% of range\n", 100.0 * err);
	EXPECT_LE(err, 0.02);

	/* g as a polynomial of I itself (the thesis' literal choice). */
	sweep = render_sweep(sim::ResponseCurve::Srgb, geometric(12, 625.0, 160000.0));
	CalibrationOptions o;
	o.basis = CalibrationOptions::Basis::Code;
	o.equalise = true;
	ASSERT_TRUE(calibrate_response(sweep, o, &result, &error)) << error;
	err = response_distance(result.response, CameraResponse::srgb());
	std::printf("calibration srgb, polynomial of I: max error %.3f %% of range\n", 100.0 * err);
	EXPECT_LE(err, 0.02);
	EXPECT_EQ(result.coefficients.size(), 11u);

	/* The result writes and reads back like any response. */
	std::ostringstream out;
	result.response.write(out);
	std::istringstream in(out.str());
	CameraResponse back;
	ASSERT_TRUE(CameraResponse::parse(in, "calibrated", &back, &error)) << error;
	EXPECT_EQ(back.log_exposures(), result.response.log_exposures());
}
