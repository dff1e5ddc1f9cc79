/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Exposure stacks: loading, nearest mode, the merge, sequences, bad stacks. */
#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <sys/stat.h>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "autoexposure/sim/exposure_stack.h"
#include "autoexposure/sim/frame_renderer.h"
#include "autoexposure/sim/radiance_statistics.h"
#include "autoexposure/sim/scene_source.h"
#include "stack_dir.h"

using namespace autoexposure;
using namespace autoexposure::sim;
using stack_test::TempDir;

namespace {

void write_text(const std::string &path, const std::string &text)
{
	std::ofstream(path) << text;
}

/* A grey image of @p value, size @p w × @p h. */
void write_png(const std::string &path, int w, int h, int value)
{
	ASSERT_TRUE(cv::imwrite(path, cv::Mat(h, w, CV_8UC1, cv::Scalar(value))));
}

/* A stack of three flat images whose grey value says which one it is. */
void write_flat_stack(const TempDir &dir, const std::string &list)
{
	write_png(dir / "a.png", 32, 24, 10);
	write_png(dir / "b.png", 32, 24, 20);
	write_png(dir / "c.png", 32, 24, 30);
	write_text(dir / "exposures.txt", list);
}

std::string open_error(const std::string &spec, StackMode mode = StackMode::Nearest)
{
	std::string error;
	SceneOptions options;
	options.stack_mode = mode;
	std::unique_ptr<SceneSource> s = SceneSource::open(spec, &error, options);
	EXPECT_FALSE(s) << spec << " opened";
	EXPECT_FALSE(error.empty());
	return error;
}

/* Luminance of the scene as the renderer sees it at w × h (all layers lit). */
cv::Mat true_luminance(const std::string &spec, int w, int h)
{
	std::string error;
	std::unique_ptr<SceneSource> s = SceneSource::open(spec, &error);
	SceneLayers layers = s->render(w, h);
	cv::Mat sum = cv::Mat::zeros(h, w, CV_32FC3);
	for (const SceneLayer &l : layers)
		sum += l.bgr;
	return luminance_rec709(sum);
}

struct MergeError {
	double p95 = 1.0;          /**< 95th percentile of |relative error| */
	double worst_octave = 1.0; /**< largest |median relative error| of an octave of radiance */
	int pixels = 0;
};

/*
 * The merge against the truth up to the merge's unknown scale. The
 * unsaturated range: radiance the shortest exposure does not clip (below
 * 90 % of full scale there) and the longest brings above 10 % of it (so
 * some image holds it at 1000 e⁻ or more). The
 * scale: the median of truth / merged over that range. Per pixel
 * |scale · merged / truth − 1|.
 */
MergeError merge_error(const cv::Mat &merged_bgr, const cv::Mat &truth,
		       const std::vector<double> &exposures_us)
{
	const SensorParameters sensor;
	const double t_min = *std::min_element(exposures_us.begin(), exposures_us.end());
	const double t_max = *std::max_element(exposures_us.begin(), exposures_us.end());
	auto code = [&](double radiance, double t_us) {
		return radiance * sensor.radiance_scale * t_us / sensor.full_well_e;
	};
	std::vector<cv::Mat> planes;
	cv::split(merged_bgr, planes);
	std::vector<double> ratios, radiance;
	for (int y = 0; y < truth.rows; y++)
		for (int x = 0; x < truth.cols; x++) {
			const double r = truth.at<float>(y, x);
			if (!(code(r, t_min) < 0.9 && code(r, t_max) > 0.1))
				continue;
			ratios.push_back(r / planes[0].at<float>(y, x));
			radiance.push_back(r);
		}
	MergeError e;
	e.pixels = static_cast<int>(ratios.size());
	if (ratios.empty())
		return e;
	std::vector<double> sorted = ratios;
	std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
	const double scale = sorted[sorted.size() / 2];
	std::vector<double> err;
	std::vector<std::vector<double>> octaves(64);
	const double r_lo = *std::min_element(radiance.begin(), radiance.end());
	for (std::size_t i = 0; i < ratios.size(); i++) {
		const double rel = scale / ratios[i] - 1.0;
		err.push_back(std::fabs(rel));
		octaves[std::min<std::size_t>(63, std::log2(radiance[i] / r_lo))].push_back(rel);
	}
	std::nth_element(err.begin(), err.begin() + err.size() * 95 / 100, err.end());
	e.p95 = err[err.size() * 95 / 100];

	e.worst_octave = 0.0;
	for (std::vector<double> &o : octaves) {
		if (o.size() < 50)
			continue;
		std::nth_element(o.begin(), o.begin() + o.size() / 2, o.end());
		e.worst_octave = std::max(e.worst_octave, std::fabs(o[o.size() / 2]));
	}
	return e;
}

struct MergeCase {
	const char *name;
	OutputFormat format;
	ResponseCurve response;
	const char *crf; /* "" recovers it from the stack */
};

class StackMerge : public ::testing::TestWithParam<MergeCase>
{
};

} /* namespace */

TEST(ExposureStack, LoadsSortedWithGainsAndComments)
{
	TempDir dir;
	write_flat_stack(dir, "# a comment\n\nc.png 0.004\t# trailing comment\n"
			      "a.png 0.001 6\n  b.png 0.002  \n");
	ExposureStack stack;
	std::string error;
	ASSERT_TRUE(ExposureStack::load(dir.path(), &stack, &error)) << error;
	ASSERT_EQ(stack.images.size(), 3u);
	/* a: 1000 µs · 2 (6 dB) ≈ 1995 µs sorts just below b's 2000 µs. */
	EXPECT_EQ(stack.images[0].file, "a.png");
	EXPECT_NEAR(stack.images[0].gain_db, 6.0, 1e-12);
	EXPECT_EQ(stack.images[1].file, "b.png");
	EXPECT_EQ(stack.images[2].file, "c.png");
	EXPECT_NEAR(stack.images[2].exposure_us, 4000.0, 1e-9);
	EXPECT_EQ(stack.images[2].line, 3);
	EXPECT_EQ(stack.images[1].pixels.at<std::uint8_t>(5, 5), 20);
}

TEST(ExposureStack, NearestPicksTheClosestInLogExposureTimesGain)
{
	TempDir dir;
	write_flat_stack(dir, "a.png 0.0001\nb.png 0.0004\nc.png 0.0016\n");
	ExposureStack stack;
	std::string error;
	ASSERT_TRUE(ExposureStack::load(dir.path(), &stack, &error)) << error;
	struct Want {
		double exposure_us, gain_db;
		const char *file;
	};
	/* Distances in ln: 150 µs is 0.41 from a, 0.98 from b; 250 µs 0.92 from a, 0.47
	 * from b; 200 µs is ln 2 from both (the darker wins); 800 µs at 20·log10(2) dB
	 * is 1600 µs. */
	const Want wants[] = {
		{150, 0, "a.png"},  {250, 0, "b.png"},   {200, 0, "a.png"},
		{400, 0, "b.png"},  {800, 6.0206, "c.png"}, {10, 0, "a.png"},
		{1e6, 0, "c.png"},  {100, 12.0412, "b.png"},
	};
	for (const Want &w : wants) {
		ExposureSettings s;
		s.exposure_us = w.exposure_us;
		s.gain_db = w.gain_db;
		EXPECT_EQ(stack.nearest(s).file, w.file)
			<< w.exposure_us << " us at " << w.gain_db << " dB";
	}

	/* The renderer returns the file's pixels, exactly, with no noise. */
	SceneOptions options;
	std::shared_ptr<const SceneSource> scene =
		SceneSource::open("stack:" + dir.path(), &error, options);
	ASSERT_TRUE(scene) << error;
	FrameRenderer r(scene);
	r.set_format({OutputFormat::Gray8, 32, 24});
	std::vector<std::uint8_t> px(32 * 24);
	for (const Want &w : wants) {
		FrameRequest req;
		req.settings.exposure_us = w.exposure_us;
		req.settings.gain_db = w.gain_db;
		r.render(req, px.data(), 32);
		const int want = w.file[0] == 'a' ? 10 : w.file[0] == 'b' ? 20 : 30;
		EXPECT_EQ(*std::min_element(px.begin(), px.end()), want) << w.exposure_us;
		EXPECT_EQ(*std::max_element(px.begin(), px.end()), want) << w.exposure_us;
	}
	/* The oracle's candidates are the stack's own settings. */
	EXPECT_EQ(scene->captured_settings(0).size(), 3u);
}

TEST(ExposureStack, NearestCropsToTheAspectAndConvertsTheFormat)
{
	TempDir dir;
	/* 80 × 40: x = column (0..79) in every row. */
	cv::Mat ramp(40, 80, CV_8UC1);
	for (int x = 0; x < 80; x++)
		ramp.col(x).setTo(x * 3);
	ASSERT_TRUE(cv::imwrite(dir / "r.png", ramp));
	write_text(dir / "exposures.txt", "r.png 0.01\n");
	std::string error;
	std::shared_ptr<const SceneSource> scene = SceneSource::open("stack:" + dir.path(), &error);
	ASSERT_TRUE(scene) << error;
	FrameRenderer r(scene);

	/* Square output: the centre 40 × 40 (columns 20..59), not the whole ramp squeezed. */
	r.set_format({OutputFormat::Gray8, 40, 40});
	std::vector<std::uint8_t> px(40 * 40);
	r.render(FrameRequest(), px.data(), 40);
	EXPECT_EQ(px[0], 20 * 3);
	EXPECT_EQ(px[39], 59 * 3);
	EXPECT_EQ(px[39 * 40], 20 * 3);

	/* GRAY16 with 12 bits: codes scaled from 255 to 4095. */
	r.set_format({OutputFormat::Gray16, 80, 40});
	SensorParameters p;
	p.bit_depth = 12;
	r.set_sensor(p);
	std::vector<std::uint16_t> px16(80 * 40);
	r.render(FrameRequest(), reinterpret_cast<std::uint8_t *>(px16.data()), 160);
	EXPECT_EQ(px16[10], std::lround(30 * 4095.0 / 255.0));

	/* BGR from grey: three equal channels. */
	r.set_format({OutputFormat::Bgr24, 80, 40});
	std::vector<std::uint8_t> bgr(80 * 40 * 3);
	r.render(FrameRequest(), bgr.data(), 240);
	EXPECT_EQ(bgr[30], 30);
	EXPECT_EQ(bgr[31], 30);
	EXPECT_EQ(bgr[32], 30);
}

TEST(ExposureStack, RawBayerIsDemosaicedAndBitsScaleCodes)
{
	TempDir dir;
	/* RGGB mosaic of R = 1000, G = 2000, B = 3000 (12-bit codes). */
	cv::Mat raw(16, 16, CV_16UC1);
	for (int y = 0; y < 16; y++)
		for (int x = 0; x < 16; x++)
			raw.at<std::uint16_t>(y, x) = (y % 2 == 0 && x % 2 == 0)   ? 1000
						      : (y % 2 == 1 && x % 2 == 1) ? 3000
										   : 2000;
	ASSERT_TRUE(cv::imwrite(dir / "raw.png", raw));
	write_text(dir / "exposures.txt", "bits 12\nbayer RGGB\nraw.png 0.002\n");
	ExposureStack stack;
	std::string error;
	ASSERT_TRUE(ExposureStack::load(dir.path(), &stack, &error)) << error;
	const cv::Mat &m = stack.images[0].pixels;
	ASSERT_EQ(m.channels(), 3);
	const cv::Vec<std::uint16_t, 3> px = m.at<cv::Vec<std::uint16_t, 3>>(8, 8);
	EXPECT_EQ(px[0], 3000); /* B */
	EXPECT_EQ(px[1], 2000);
	EXPECT_EQ(px[2], 1000); /* R */
	EXPECT_EQ(stack.images[0].max_code, 4095.0);
}

TEST_P(StackMerge, MergesBackTheRenderedRadianceWithinFivePercent)
{
	const MergeCase &c = GetParam();
	TempDir dir;
	const int w = 320, h = 240;
	const std::vector<double> t = stack_test::wide_exposures_us();
	std::string error;
	ASSERT_TRUE(stack_test::render_stack(dir.path(), "builtin:default", t, c.format, w, h,
					     c.response, 0, &error))
		<< error;
	SceneOptions options;
	options.stack_mode = StackMode::Merge;
	options.stack_response = c.crf;
	std::unique_ptr<SceneSource> s = SceneSource::open("stack:" + dir.path(), &error, options);
	ASSERT_TRUE(s) << error;
	const auto *stack = dynamic_cast<const StackScene *>(s.get());
	ASSERT_TRUE(stack);
	ASSERT_EQ(stack->radiance().size(), 1u);
	cv::Mat truth = true_luminance("builtin:default", w, h);
	cv::Mat merged = stack->radiance()[0];
	if (c.format == OutputFormat::Bgr24) {
		/* Compare luminance: the channels are each merged on their own. */
		cv::Mat lum = luminance_rec709(merged);
		cv::cvtColor(lum, merged, cv::COLOR_GRAY2BGR);
	}
	const MergeError e = merge_error(merged, truth, t);
	EXPECT_GT(e.pixels, w * h / 2);
	EXPECT_LE(e.p95, 0.05) << c.name;
	EXPECT_LE(e.worst_octave, 0.05) << c.name;
	std::printf("[ merge    ] %s: 95th percentile error %.2f %%, worst octave median %.2f %% "
		    "over %d pixels\n",
		    c.name, 100.0 * e.p95, 100.0 * e.worst_octave, e.pixels);
}

INSTANTIATE_TEST_SUITE_P(
	Stacks, StackMerge,
	::testing::Values(MergeCase{"gray8_linear_recovered", OutputFormat::Gray8,
				    ResponseCurve::Linear, ""},
			  MergeCase{"gray16_linear_given", OutputFormat::Gray16,
				    ResponseCurve::Linear, "builtin:linear"},
			  MergeCase{"gray8_gamma_recovered", OutputFormat::Gray8,
				    ResponseCurve::Gamma, ""},
			  MergeCase{"bgr24_srgb_given", OutputFormat::Bgr24, ResponseCurve::Srgb,
				    "builtin:srgb"}),
	[](const ::testing::TestParamInfo<MergeCase> &i) { return std::string(i.param.name); });

TEST(ExposureStack, MergeRendersEachImageBackAtItsOwnExposure)
{
	TempDir dir;
	const std::vector<double> t = stack_test::wide_exposures_us();
	std::string error;
	ASSERT_TRUE(stack_test::render_stack(dir.path(), "builtin:default", t, OutputFormat::Gray8,
					     160, 120, ResponseCurve::Linear, 0, &error));
	SceneOptions options;
	options.stack_mode = StackMode::Merge;
	std::shared_ptr<const SceneSource> s = SceneSource::open("stack:" + dir.path(), &error, options);
	ASSERT_TRUE(s) << error;
	EXPECT_TRUE(s->captured_settings(0).empty());
	FrameRenderer r(s);
	r.set_format({OutputFormat::Gray8, 160, 120});
	ExposureStack stack;
	ASSERT_TRUE(ExposureStack::load(dir.path(), &stack, &error));
	std::vector<std::uint8_t> px(160 * 120);
	/* Mean code within 5 % of the real image's: the merge's units are the stack's. */
	for (std::size_t k = 3; k < 8; k++) {
		FrameRequest req;
		req.settings = stack.images[k].settings();
		r.render(req, px.data(), 160);
		const double mean = cv::mean(cv::Mat(120, 160, CV_8UC1, px.data()))[0];
		const double real = cv::mean(stack.images[k].pixels)[0];
		EXPECT_NEAR(mean / real, 1.0, 0.05) << stack.images[k].file;
	}
}

TEST(ExposureStack, SequencePlaysSubFoldersAndHoldsTheLast)
{
	TempDir dir;
	for (int n : {0, 1, 2}) {
		const std::string sub = dir / std::to_string(n);
		ASSERT_EQ(::mkdir(sub.c_str(), 0777), 0);
		write_png(sub + "/a.png", 32, 24, 10 + n);
		write_png(sub + "/b.png", 32, 24, 100 + n);
		write_text(sub + "/exposures.txt", "a.png 0.001\nb.png 0.01\n");
	}
	ASSERT_EQ(::mkdir((dir / "notes").c_str(), 0777), 0); /* not numbered: ignored */
	std::string error;
	std::shared_ptr<const SceneSource> s = SceneSource::open("stack-seq:" + dir.path(), &error);
	ASSERT_TRUE(s) << error;
	FrameRenderer r(s);
	r.set_format({OutputFormat::Gray8, 32, 24});
	std::vector<std::uint8_t> px(32 * 24);
	const int frames[] = {0, 1, 2, 3, 50};
	const int instants[] = {0, 1, 2, 2, 2};
	for (int i = 0; i < 5; i++) {
		FrameRequest req;
		req.index = frames[i];
		req.settings.exposure_us = 8000.0;
		r.render(req, px.data(), 32);
		EXPECT_EQ(px[0], 100 + instants[i]) << "frame " << frames[i];
	}
}

TEST(ExposureStack, BadStacksSayWhatIsWrong)
{
	{
		TempDir dir;
		EXPECT_NE(open_error("stack:" + dir.path()).find("empty folder"), std::string::npos);
	}
	EXPECT_NE(open_error("stack:" + std::string("/nonexistent-stack-dir")).find("no such folder"),
		  std::string::npos);
	{
		TempDir dir;
		write_png(dir / "a.png", 32, 24, 10);
		EXPECT_NE(open_error("stack:" + dir.path()).find("exposures.txt: cannot open"),
			  std::string::npos);
	}
	struct Case {
		const char *list;
		const char *want;
	};
	const Case cases[] = {
		{"a.png 0.001\nmissing.png 0.002\n", "missing.png: missing image (listed on line 2)"},
		{"a.png 0.001\nbad.png 0.002\n", "bad.png: unreadable image (listed on line 2)"},
		{"a.png 0.001\nsub.png 0.002\n", "sub.png: is a directory, not an image (listed on line 2)"},
		{"a.png 0.001\nbig.png 0.002\n", "is 64x48 with 1 channel(s) but a.png is 32x24"},
		{"# c\na.png 0\n", ":2: exposure 0 s of a.png is not positive"},
		{"a.png -0.01\n", ":1: exposure -0.01 s of a.png is not positive"},
		{"a.png 0.001\nb.png 0.001\n", ":2: exposure of b.png (0.001 s, 0 dB) equals that of a.png (line 1)"},
		{"a.png 0.001\nb.png 0.0005 6.0206\n", "equals that of a.png"},
		{"a.png 0.001\n\na.png 0.002\n", ":3: a.png is listed twice (also line 1)"},
		{"a.png\n", ":1: expected 'FILE SECONDS [GAIN_DB]', got 'a.png'"},
		{"a.png 1ms\n", ":1: exposure '1ms' of a.png is not a number of seconds"},
		{"a.png 0.001 loud\n", ":1: gain 'loud' of a.png is not a number of dB"},
		/* Found by fuzz_exposure_stack: the exposure value overflowed to infinity. */
		{"a.png 1e308\n", ":1: exposure 1e308 s of a.png is longer than"},
		{"a.png 0.001 300\n", ":1: gain 300 dB of a.png is outside"},
		{"a.png 0.001 0 extra\n", ":1: expected 'FILE SECONDS [GAIN_DB]'"},
		{"a.png nan\n", "is not a number of seconds"},
		{"bayer RGBG\na.png 0.001\n", ":1: unknown Bayer pattern 'RGBG'"},
		{"bits 17\na.png 0.001\n", ":1: bits '17' is not an integer 1..16"},
		{"# only comments\n\n", "lists no images"},
	};
	for (const Case &c : cases) {
		TempDir dir;
		write_png(dir / "a.png", 32, 24, 10);
		write_png(dir / "b.png", 32, 24, 20);
		write_png(dir / "big.png", 64, 48, 20);
		write_text(dir / "bad.png", "not a png");
		ASSERT_EQ(mkdir((dir / "sub.png").c_str(), 0700), 0);
		write_text(dir / "exposures.txt", c.list);
		const std::string error = open_error("stack:" + dir.path());
		EXPECT_NE(error.find(c.want), std::string::npos)
			<< "list '" << c.list << "' gave: " << error;
	}
	{
		TempDir dir;
		write_png(dir / "a.png", 32, 24, 10);
		EXPECT_NE(open_error("stack-seq:" + dir.path()).find("no numbered sub-folders"),
			  std::string::npos);
	}
	{
		/* Merge mode needs ≥ 3 images to recover a response, and says to give one. */
		TempDir dir;
		write_png(dir / "a.png", 32, 24, 10);
		write_png(dir / "b.png", 32, 24, 20);
		write_text(dir / "exposures.txt", "a.png 0.001\nb.png 0.002\n");
		const std::string error = open_error("stack:" + dir.path(), StackMode::Merge);
		EXPECT_NE(error.find("cannot recover the camera response"), std::string::npos) << error;
		EXPECT_NE(error.find("crf-file"), std::string::npos) << error;
	}
}
