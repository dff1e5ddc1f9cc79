/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Focus and depth: the thin lens, depth planes, scene depth, the moving box. */
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "autoexposure/sim/box_script.h"
#include "autoexposure/sim/defocus_blur.h"
#include "autoexposure/sim/frame_renderer.h"
#include "autoexposure/sim/illumination_script.h"
#include "autoexposure/sim/radiance_file_scene.h"
#include "autoexposure/sim/scene_source.h"
#include "comma_locale.h"
#include "stack_dir.h"

using namespace autoexposure;
using namespace autoexposure::sim;

namespace {

/*
 * A test scene: vertical stripes @p stripe_px wide (reflectance 0.05 / 0.5) whose
 * depth is @p left_m on the left half and @p right_m on the right half
 * (0: no depth information).
 */
class StripeScene : public SceneSource
{
public:
	StripeScene(double left_m, double right_m, int stripe_px = 32)
		: left_m_(left_m), right_m_(right_m), stripe_px_(stripe_px)
	{
	}
	std::string description() const override { return "stripes"; }
	SceneLayers render(int width, int height) const override
	{
		cv::Mat bgr(height, width, CV_32FC3);
		for (int y = 0; y < height; y++)
			for (int x = 0; x < width; x++) {
				const float v = (x / stripe_px_) % 2 ? 0.5f : 0.05f;
				bgr.at<cv::Vec3f>(y, x) = cv::Vec3f(v, v, v);
			}
		return { { kLayerDaylight, bgr } };
	}
	cv::Mat depth(int width, int height) const override
	{
		if (left_m_ <= 0.0)
			return cv::Mat();
		cv::Mat z(height, width, CV_32FC1, cv::Scalar(right_m_));
		z.colRange(0, width / 2).setTo(cv::Scalar(left_m_));
		return z;
	}

private:
	double left_m_, right_m_;
	int stripe_px_;
};

/* A sensor without visible noise, so edge widths can be measured. */
SensorParameters quiet_sensor()
{
	SensorParameters p;
	p.bit_depth = 16;
	p.full_well_e = 1e7;
	p.read_noise_e = 0.0;
	p.radiance_scale = 1000.0;
	return p;
}

cv::Mat render(FrameRenderer &r, double focus, std::uint64_t frame = 0, double exposure_us = 10000.0)
{
	cv::Mat m(r.format().height, r.format().width, CV_16UC1);
	FrameRequest req;
	req.index = frame;
	req.settings.exposure_us = exposure_us;
	req.settings.focus = focus;
	r.render(req, m.data, static_cast<std::ptrdiff_t>(m.step));
	cv::Mat f;
	m.convertTo(f, CV_64F);
	return f;
}

/*
 * Blur σ of the stripe edges (@p stripe_px apart) in columns [x0, x1): the
 * square root of the second moment of |d/dx| of the column means about
 * each edge (the means, so that shot noise does not widen it).
 */
double measured_sigma_px(const cv::Mat &img, int x0, int x1, int stripe_px)
{
	cv::Mat mean;
	cv::reduce(img, mean, 0, cv::REDUCE_AVG, CV_64F);
	const double *row = mean.ptr<double>(0);
	const int half = stripe_px / 2;
	double sum_var = 0.0;
	int edges = 0;
	for (int e = stripe_px; e + half <= x1; e += stripe_px) {
		if (e - half < x0)
			continue;
		double peak = 0.0;
		for (int x = e - half; x < e + half - 1; x++)
			peak = std::max(peak, std::fabs(row[x + 1] - row[x]));
		double w = 0.0, m1 = 0.0, m2 = 0.0;
		for (int x = e - half; x < e + half - 1; x++) {
			/* Below 0.5 % of the peak is noise (a Gaussian's tail there holds < 1 % of σ²). */
			double g = std::fabs(row[x + 1] - row[x]);
			if (g < 0.005 * peak)
				g = 0.0;
			const double at = x + 0.5 - e;
			w += g, m1 += g * at, m2 += g * at * at;
		}
		sum_var += m2 / w - (m1 / w) * (m1 / w);
		edges++;
	}
	return std::sqrt(std::max(0.0, sum_var / edges));
}

double gradient_energy(const cv::Mat &img, const cv::Rect &r)
{
	cv::Mat dx;
	cv::Sobel(img(r), dx, CV_64F, 1, 0);
	return cv::norm(dx, cv::NORM_L2SQR);
}

/* A 64×48 radiance file of 8-px squares, 0.5 and 0.05. */
bool write_checker(const std::string &path)
{
	cv::Mat img(48, 64, CV_32FC3);
	for (int y = 0; y < img.rows; y++)
		for (int x = 0; x < img.cols; x++) {
			const float v = (x / 8 + y / 8) % 2 ? 0.5f : 0.05f;
			img.at<cv::Vec3f>(y, x) = cv::Vec3f(v, v, v);
		}
	return cv::imwrite(path, img);
}

} /* namespace */

/* The thin lens pinned by hand: σ = 0.04 · width · |1/z − focus · 1 D|. */
TEST(ThinLens, SigmaFollowsTheCircleOfConfusion)
{
	EXPECT_DOUBLE_EQ(focused_dioptres(0.25), 0.25);
	EXPECT_DOUBLE_EQ(focus_for_depth(2.0), 0.5);
	EXPECT_DOUBLE_EQ(focus_for_depth(1.0), 1.0);
	EXPECT_DOUBLE_EQ(kDefaultDepthM, 2.0);
	/* σ is quantised to 1/8 px. */
	/* z = 1 m, focus 0.25 (4 m), 640 px: 0.04 · 640 · |1 − 0.25| = 19.2 → 19.25 px. */
	EXPECT_DOUBLE_EQ(defocus_sigma_px(1.0, 0.25, 640), 19.25);
	/* z = 4 m, focus 0.75: 0.04 · 320 · |0.25 − 0.75| = 6.4 → 6.375 px. */
	EXPECT_DOUBLE_EQ(defocus_sigma_px(0.25, 0.75, 320), 6.375);
	/* z = 1 m, focus 0.5, 500 px: 0.04 · 500 · 0.5 = 10 px exactly. */
	EXPECT_DOUBLE_EQ(defocus_sigma_px(1.0, 0.5, 500), 10.0);
	/* Without depth (2 m), as before: 0.04 · 640 · |0.5 − 0| = 12.8 → 12.75 px at 0 and 1. */
	EXPECT_DOUBLE_EQ(defocus_sigma_px(0.0, 640), 12.75);
	EXPECT_DOUBLE_EQ(defocus_sigma_px(1.0, 640), 12.75);
	EXPECT_DOUBLE_EQ(defocus_sigma_px(0.5, 640), 0.0);
	/* Quantised to 1/8 px: 0.04 · 100 · 0.0101 = 0.0404 → 0. */
	EXPECT_DOUBLE_EQ(defocus_sigma_px(0.5101, 100), 0.0);
}

/* The rendered blur grows with |1/z − 1/z_f| as the thin lens says. */
TEST(DepthDefocus, BlurGrowsWithDefocusInDioptres)
{
	FrameRenderer r(std::make_shared<StripeScene>(1.0, 1.0, 80)); /* all at 1 m */
	r.set_format({ OutputFormat::Gray16, 320, 64 });
	r.set_sensor(quiet_sensor());
	double previous = -1.0;
	for (double focus : { 1.0, 0.875, 0.75, 0.5, 0.25 }) {
		const double expected = 0.04 * 320 * (1.0 - focus); /* 0, 1.6, 3.2, 6.4, 9.6 px */
		const double sigma = measured_sigma_px(render(r, focus), 0, 320, 80);
		EXPECT_NEAR(sigma, expected, 0.08 * expected + 0.15)
			<< "focus " << focus;
		EXPECT_GT(sigma, previous);
		previous = sigma;
	}
}

/* Each half is sharpest at the focus that maps to its depth. */
TEST(DepthDefocus, RegionIsSharpestAtItsFocus)
{
	/* Left at 1.25 m (focus 0.8), right at 4 m (focus 0.25). */
	FrameRenderer r(std::make_shared<StripeScene>(1.25, 4.0));
	r.set_format({ OutputFormat::Gray16, 320, 64 });
	r.set_sensor(quiet_sensor());
	const cv::Rect left(40, 8, 60, 48), right(220, 8, 60, 48);
	double best_left = -1.0, best_right = -1.0, e_left = -1.0, e_right = -1.0;
	for (int i = 0; i <= 20; i++) {
		const double focus = 0.05 * i;
		const cv::Mat img = render(r, focus);
		const double l = gradient_energy(img, left), rr = gradient_energy(img, right);
		if (l > e_left)
			e_left = l, best_left = focus;
		if (rr > e_right)
			e_right = rr, best_right = focus;
	}
	EXPECT_NEAR(best_left, focus_for_depth(1.25), 1e-9);
	EXPECT_NEAR(best_right, focus_for_depth(4.0), 1e-9);
}

/* A scene without depth is sharp at 0.5 and blurs symmetrically, as before. */
TEST(DepthDefocus, SceneWithoutDepthIsAtTwoMetres)
{
	FrameRenderer flat(std::make_shared<StripeScene>(0.0, 0.0));
	FrameRenderer at2(std::make_shared<StripeScene>(2.0, 2.0));
	for (FrameRenderer *r : { &flat, &at2 }) {
		r->set_format({ OutputFormat::Gray16, 320, 64 });
		r->set_sensor(quiet_sensor());
	}
	for (double focus : { 0.0, 0.3, 0.5, 0.9 })
		EXPECT_EQ(cv::norm(render(flat, focus), render(at2, focus), cv::NORM_INF), 0.0)
			<< "focus " << focus;
	EXPECT_NEAR(measured_sigma_px(render(flat, 0.0), 0, 320, 32),
		    measured_sigma_px(render(flat, 1.0), 0, 320, 32), 1e-6);
}

/* A few focus values are kept: going back to one renders the same frame. */
TEST(DepthDefocus, CachedFocusGivesTheSameFrame)
{
	FrameRenderer r(std::make_shared<StripeScene>(1.25, 4.0));
	r.set_format({ OutputFormat::Gray16, 320, 64 });
	r.set_sensor(quiet_sensor());
	const cv::Mat first = render(r, 0.3);
	render(r, 0.7);
	render(r, 0.1);
	EXPECT_EQ(cv::norm(first, render(r, 0.3), cv::NORM_INF), 0.0);
}

TEST(SceneDepth, ConstantDepthForARadianceFile)
{
	stack_test::TempDir dir;
	const std::string path = dir / "checker.pfm";
	ASSERT_TRUE(write_checker(path));

	std::string error;
	SceneOptions at1;
	at1.depth = "1";
	std::shared_ptr<SceneSource> near = SceneSource::open(path, &error, at1);
	ASSERT_TRUE(near) << error;
	std::shared_ptr<SceneSource> none = SceneSource::open(path, &error);
	ASSERT_TRUE(none) << error;
	EXPECT_TRUE(none->depth(64, 48).empty());
	const cv::Mat z = near->depth(64, 48);
	ASSERT_EQ(z.type(), CV_32FC1);
	EXPECT_EQ(cv::norm(z, cv::Mat(48, 64, CV_32FC1, cv::Scalar(1.0)), cv::NORM_INF), 0.0);

	/* At 1 m, focus 1 is sharp and focus 0.5 blurs as much as focus 0 does at 2 m. */
	FrameRenderer rn(near), r0(none);
	for (FrameRenderer *r : { &rn, &r0 }) {
		r->set_format({ OutputFormat::Gray16, 64, 48 });
		r->set_sensor(quiet_sensor());
	}
	EXPECT_EQ(cv::norm(render(rn, 1.0), render(r0, 0.5), cv::NORM_INF), 0.0);
	EXPECT_EQ(cv::norm(render(rn, 0.5), render(r0, 0.0), cv::NORM_INF), 0.0);
	EXPECT_GT(cv::norm(render(rn, 1.0), render(rn, 0.5), cv::NORM_INF), 0.0);
}

TEST(SceneDepth, DepthImageInMillimetres)
{
	stack_test::TempDir dir;
	cv::Mat img(48, 64, CV_32FC3);
	for (int x = 0; x < img.cols; x++)
		img.col(x).setTo(cv::Scalar::all((x / 4) % 2 ? 0.5 : 0.05));
	const std::string path = dir / "stripes.pfm";
	ASSERT_TRUE(cv::imwrite(path, img));
	cv::Mat mm(48, 64, CV_16UC1, cv::Scalar(4000));
	mm.colRange(0, 32).setTo(cv::Scalar(1000));
	const std::string depth_path = dir / "depth.png";
	ASSERT_TRUE(cv::imwrite(depth_path, mm));

	std::string error;
	SceneOptions o;
	o.depth = depth_path;
	std::shared_ptr<SceneSource> s = SceneSource::open(path, &error, o);
	ASSERT_TRUE(s) << error;
	const cv::Mat z = s->depth(64, 48);
	EXPECT_NEAR(z.at<float>(10, 5), 1.0f, 1e-5);
	EXPECT_NEAR(z.at<float>(10, 60), 4.0f, 1e-4);

	FrameRenderer r(s);
	r.set_format({ OutputFormat::Gray16, 64, 48 });
	r.set_sensor(quiet_sensor());
	const cv::Rect left(4, 4, 20, 40), right(40, 4, 20, 40);
	const cv::Mat at1 = render(r, 1.0), at025 = render(r, 0.25);
	EXPECT_GT(gradient_energy(at1, left), 2.0 * gradient_energy(at025, left));
	EXPECT_GT(gradient_energy(at025, right), 2.0 * gradient_energy(at1, right));
}

TEST(SceneDepth, BadDepthIsRefusedWithAReason)
{
	stack_test::TempDir dir;
	const std::string path = dir / "flat.pfm";
	ASSERT_TRUE(cv::imwrite(path, cv::Mat(48, 64, CV_32FC3, cv::Scalar::all(0.2))));
	const std::string small = dir / "small.png", eight = dir / "eight.png", holes = dir / "holes.png";
	ASSERT_TRUE(cv::imwrite(small, cv::Mat(24, 32, CV_16UC1, cv::Scalar(1000))));
	ASSERT_TRUE(cv::imwrite(eight, cv::Mat(48, 64, CV_8UC1, cv::Scalar(100))));
	cv::Mat with_holes(48, 64, CV_16UC1, cv::Scalar(1000));
	with_holes(cv::Rect(0, 0, 4, 2)).setTo(cv::Scalar(0));
	ASSERT_TRUE(cv::imwrite(holes, with_holes));

	const struct {
		std::string scene, depth, words;
	} cases[] = {
		{ path, "0", "> 0" },
		{ path, "-2", "> 0" },
		{ path, "inf", "> 0" },
		{ path, dir / "missing.exr", "No such file" },
		{ path, small, "is 32x24 but the scene is 64x48" },
		{ path, eight, "8-bit" },
		{ path, holes, "8 pixels" },
		{ path, path + ".txt", "No such file" },
		{ path, dir.path(), "is a directory, not a regular file" },
		{ "builtin:default", "2", "only to radiance-file scenes" },
	};
	for (const auto &c : cases) {
		std::string error;
		SceneOptions o;
		o.depth = c.depth;
		EXPECT_FALSE(SceneSource::open(c.scene, &error, o)) << c.depth;
		EXPECT_NE(error.find(c.words), std::string::npos) << c.depth << ": " << error;
	}
}

/*
 * With the lens at 2 m, a nearer scene never blurs less: down to 1e-300 m
 * (as a float 0, which read as far away: 1e-50 m blurred like 1 m) and in
 * a depth image whose 1/z overflows a float. Below 1 mm all blur alike.
 */
TEST(SceneDepth, NearerNeverBlursLess)
{
	stack_test::TempDir dir;
	const std::string path = dir / "checker.pfm";
	ASSERT_TRUE(write_checker(path));
	const cv::Rect all(0, 0, 64, 48);
	auto energy = [&](const std::string &depth) {
		std::string error;
		SceneOptions o;
		o.depth = depth;
		std::shared_ptr<SceneSource> s = SceneSource::open(path, &error, o);
		EXPECT_TRUE(s) << depth << ": " << error;
		if (!s)
			return -1.0;
		FrameRenderer r(s);
		r.set_format({ OutputFormat::Gray16, 64, 48 });
		r.set_sensor(quiet_sensor());
		return gradient_energy(render(r, 0.5), all);
	};
	const char *depths[] = { "1", "0.5", "0.1", "0.01", "1e-3", "1e-5", "1e-38", "1e-45",
				 "1e-50", "1e-100", "1e-200", "1e-300" };
	double previous = energy("2");
	const double at_1mm = energy("1e-3");
	for (const char *d : depths) {
		const double e = energy(d);
		EXPECT_LE(e, previous * (1.0 + 1e-9)) << d << " m blurs less than the depth before it";
		previous = e;
		if (std::strtod(d, nullptr) <= 1e-3) {
			EXPECT_EQ(e, at_1mm) << d << " m";
		}
	}

	/* A float depth image of 1e-40 m (1/z = +Inf as a float) is 1 mm too. */
	const std::string tiny = dir / "tiny.pfm";
	ASSERT_TRUE(cv::imwrite(tiny, cv::Mat(48, 64, CV_32FC1, cv::Scalar(1e-40))));
	EXPECT_EQ(energy(tiny), at_1mm);
}

/* However large σ gets (inf included), defocus_blur never blurs less than a
 * smaller σ: the box was lround(inf) = 1 px wide, i.e. no blur. */
TEST(DefocusBlur, HugeSigmaNeverBlursLess)
{
	cv::Mat noise(64, 96, CV_32FC1);
	cv::RNG rng(7);
	rng.fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
	const cv::Rect all(0, 0, 96, 64);
	double previous = gradient_energy(noise, all);
	for (double sigma : { 0.5, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0, 96.0, 200.0, 1e3, 1e51, 1e155,
			      1e200, std::numeric_limits<double>::infinity() }) {
		cv::Mat out;
		defocus_blur(noise, &out, sigma);
		ASSERT_EQ(out.size(), noise.size());
		const double e = gradient_energy(out, all);
		EXPECT_TRUE(std::isfinite(e)) << sigma;
		EXPECT_LE(e, previous * (1.0 + 1e-6)) << "σ " << sigma << " blurs less than the one before";
		previous = e;
	}
	cv::Mat out;
	defocus_blur(noise, &out, std::numeric_limits<double>::quiet_NaN());
	EXPECT_EQ(cv::norm(out, noise, cv::NORM_INF), 0.0) << "NaN: no blur";
}

/* scene-depth=2.5 is a distance under a comma-decimal locale too, not a file name. */
TEST(SceneDepth, DistanceIgnoresTheProcessLocale)
{
	stack_test::TempDir dir;
	const std::string path = dir / "flat.pfm";
	ASSERT_TRUE(cv::imwrite(path, cv::Mat(48, 64, CV_32FC3, cv::Scalar::all(0.2))));
	locale_test::CommaLocale comma;
	if (!comma.active())
		GTEST_SKIP() << comma.why_not();

	std::string error;
	SceneOptions o;
	o.depth = "2.5";
	std::shared_ptr<SceneSource> s = SceneSource::open(path, &error, o);
	ASSERT_TRUE(s) << error;
	EXPECT_FLOAT_EQ(s->depth(64, 48).at<float>(10, 10), 2.5f);
	o.depth = "1e-400";
	EXPECT_FALSE(SceneSource::open(path, &error, o));
	EXPECT_NE(error.find("> 0"), std::string::npos) << "out of range is still a number: " << error;
}

/* The procedural room carries depth: the back wall where focus 0.5 is sharp. */
TEST(SceneDepth, RoomHasDepth)
{
	std::string error;
	std::unique_ptr<SceneSource> room = SceneSource::open("builtin:default", &error);
	ASSERT_TRUE(room);
	const cv::Mat z = room->depth(640, 480);
	ASSERT_EQ(z.type(), CV_32FC1);
	EXPECT_FLOAT_EQ(z.at<float>(100, 400), 2.0f) << "the wall";
	EXPECT_LT(z.at<float>(479, 320), 1.96f) << "the floor comes nearer";
	double lo, hi;
	cv::minMaxLoc(z, &lo, &hi);
	EXPECT_GE(lo, 1.95 - 1e-4);
	EXPECT_LE(hi, 2.05 + 1e-4);
}

TEST(BoxScript, ParsesAndRefuses)
{
	BoxScript b;
	std::string error;
	ASSERT_TRUE(BoxScript::parse("box,from=3,to=1,frames=10,size=0.2", &b, &error)) << error;
	EXPECT_TRUE(b.active());
	EXPECT_DOUBLE_EQ(b.depth_m(0), 3.0);
	EXPECT_DOUBLE_EQ(b.depth_m(5), 2.0);
	EXPECT_DOUBLE_EQ(b.depth_m(50), 1.0);
	/* Side: 1.2 · 480 · 0.2 / 2 = 57.6 px at frame 5. */
	EXPECT_DOUBLE_EQ(b.pose(5, 640, 480).side_px, 57.6);
	EXPECT_EQ(b.edges(5, 640, 480).size(), 8u);
	for (const char *bad : { "box,depth=2", "box,from=0", "box,white=0.1,black=0.2", "crate", "box;box" }) {
		BoxScript keep = b;
		error.clear();
		EXPECT_FALSE(BoxScript::parse(bad, &keep, &error)) << bad;
		EXPECT_FALSE(error.empty()) << bad;
		EXPECT_TRUE(keep == b) << bad;
	}
	ASSERT_TRUE(BoxScript::parse("none", &b, &error));
	EXPECT_FALSE(b.active());
}

/* The box is defocused by its own depth: sharp at its focus, blurred at the wall's. */
TEST(BoxScript, BoxIsSharpAtItsOwnFocus)
{
	FrameRenderer r(std::make_shared<StripeScene>(0.0, 0.0));
	r.set_format({ OutputFormat::Gray16, 320, 240 });
	r.set_sensor(quiet_sensor());
	BoxScript box;
	std::string error;
	ASSERT_TRUE(BoxScript::parse("box,x=0.5,y=0.5,size=0.2,from=1.25,to=1.25", &box, &error));
	r.set_box(box);
	/* Side 1.2 · 240 · 0.2 / 1.25 = 46 px about (159.5, 119.5): its top edge at y ≈ 96.5. */
	const cv::Rect top_edge(140, 90, 40, 14);
	const double at_box = gradient_energy(render(r, focus_for_depth(1.25)).t(),
					      cv::Rect(top_edge.y, top_edge.x, top_edge.height, top_edge.width));
	const double at_wall = gradient_energy(render(r, 0.5).t(),
					       cv::Rect(top_edge.y, top_edge.x, top_edge.height, top_edge.width));
	EXPECT_GT(at_box, 3.0 * at_wall);
}
