/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * Metering: weighted mean luma under full frame, rectangle, centre-weighted
 * and arbitrary masks, clipped/dark shares, and parsing of a region.
 */
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "autoexposure/metering.h"
#include "autoexposure/metrics/reference_kernels.h"
#include "../../src/luma_rows.h"

using namespace autoexposure;

namespace {

constexpr double kEps = 1e-12;

/* A Gray8 image owning its memory; stride padding filled with 255 so that
 * reading it would show up in the mean. */
struct Gray8Image {
	int width, height, stride;
	std::vector<std::uint8_t> data;

	Gray8Image(int w, int h, int pad = 3)
		: width(w), height(h), stride(w + pad),
		  data(static_cast<std::size_t>((w + pad) * h), 255)
	{
		for (int y = 0; y < h; y++)
			for (int x = 0; x < w; x++)
				at(x, y) = 0;
	}
	std::uint8_t &at(int x, int y) { return data[static_cast<std::size_t>(y * stride + x)]; }
	std::uint8_t at(int x, int y) const { return data[static_cast<std::size_t>(y * stride + x)]; }
	ImageView view() const { return ImageView::gray8(data.data(), width, height, stride); }
};

MeteringSpec full_frame()
{
	return MeteringSpec{};
}

MeteringSpec rectangle(double x, double y, double w, double h)
{
	MeteringSpec s;
	s.mode = MeteringMode::Rectangle;
	s.rect = NormalizedRect{x, y, w, h};
	return s;
}

MeteringSpec mask(int cols, int rows, std::vector<float> weights)
{
	MeteringSpec s;
	s.mode = MeteringMode::Mask;
	s.mask.cols = cols;
	s.mask.rows = rows;
	s.mask.weights = std::move(weights);
	return s;
}

MeteringSpec centre_weighted()
{
	MeteringSpec s;
	s.mode = MeteringMode::CentreWeighted;
	return s;
}

/* 4×4 image with value 16·y + 4·x at (x, y): every pixel distinct. */
Gray8Image ramp4x4()
{
	Gray8Image img(4, 4);
	for (int y = 0; y < 4; y++)
		for (int x = 0; x < 4; x++)
			img.at(x, y) = static_cast<std::uint8_t>(16 * y + 4 * x);
	return img;
}

} /* namespace */

TEST(Metering, FullFrameMeanByHand)
{
	/* 2×2 {0, 51 / 102, 255}: (0 + 51 + 102 + 255) / (4 · 255) = 408 / 1020 = 0.4.
	 * Saturated (≥ ceil(0.98 · 255) = 250): only 255 → 1/4.
	 * Dark (≤ floor(0.02 · 255) = 5): only 0 → 1/4. */
	Gray8Image img(2, 2);
	img.at(0, 0) = 0;
	img.at(1, 0) = 51;
	img.at(0, 1) = 102;
	img.at(1, 1) = 255;
	const MeteringResult r = meter(img.view(), full_frame());
	EXPECT_NEAR(r.mean, 0.4, kEps);
	EXPECT_NEAR(r.saturated_fraction, 0.25, kEps);
	EXPECT_NEAR(r.dark_fraction, 0.25, kEps);
	EXPECT_DOUBLE_EQ(r.weight, 4.0);
}

TEST(Metering, SaturatedAndDarkThresholds)
{
	/* 8-bit thresholds are 250 (≥ 98 % of 255 = 249.9) and 5 (≤ 2 % = 5.1):
	 * {249, 250, 5, 6}: one saturated, one dark; mean 510 / 1020 = 0.5. */
	Gray8Image img(4, 1);
	img.at(0, 0) = 249;
	img.at(1, 0) = 250;
	img.at(2, 0) = 5;
	img.at(3, 0) = 6;
	const MeteringResult r = meter(img.view(), full_frame());
	EXPECT_NEAR(r.mean, 0.5, kEps);
	EXPECT_NEAR(r.saturated_fraction, 0.25, kEps);
	EXPECT_NEAR(r.dark_fraction, 0.25, kEps);
}

TEST(Metering, Gray16UsesRealBitDepth)
{
	/* 10 bits, every sample 1023 → 1023 / 1023 = 1.0 (not 1023 / 65535). */
	std::vector<std::uint16_t> full = {1023, 1023, 1023, 1023};
	MeteringResult r = meter(ImageView::gray16(full.data(), 2, 2, 4, 10), full_frame());
	EXPECT_NEAR(r.mean, 1.0, kEps);
	EXPECT_NEAR(r.saturated_fraction, 1.0, kEps);

	/* 10 bits {512, 0, 2000 (clipped to 1023), 1023}:
	 * (512 + 0 + 1023 + 1023) / (4 · 1023) = 2558 / 4092. */
	std::vector<std::uint16_t> mixed = {512, 0, 2000, 1023};
	r = meter(ImageView::gray16(mixed.data(), 2, 2, 4, 10), full_frame());
	EXPECT_NEAR(r.mean, 2558.0 / 4092.0, kEps);
	EXPECT_NEAR(r.dark_fraction, 0.25, kEps);
	EXPECT_NEAR(r.saturated_fraction, 0.5, kEps);

	/* 10-bit thresholds: saturated ≥ ceil(0.98 · 1023 = 1002.54) = 1003,
	 * dark ≤ floor(0.02 · 1023 = 20.46) = 20. {1003, 1002, 20, 21}. */
	std::vector<std::uint16_t> edges = {1003, 1002, 20, 21};
	r = meter(ImageView::gray16(edges.data(), 4, 1, 8, 10), full_frame());
	EXPECT_NEAR(r.saturated_fraction, 0.25, kEps);
	EXPECT_NEAR(r.dark_fraction, 0.25, kEps);
	EXPECT_NEAR(r.mean, 2046.0 / 4092.0, kEps);

	/* 12 bits, 4095 and 0 → 0.5. */
	std::vector<std::uint16_t> twelve = {4095, 0};
	r = meter(ImageView::gray16(twelve.data(), 2, 1, 4, 12), full_frame());
	EXPECT_NEAR(r.mean, 0.5, kEps);

	/* 16 bits, 65535 and 0 with a padded stride (pad word 65535 must be
	 * ignored): 0.5. */
	std::vector<std::uint16_t> sixteen = {65535, 0, 65535, 0, 65535, 65535};
	r = meter(ImageView::gray16(sixteen.data(), 2, 2, 6, 16), full_frame());
	EXPECT_NEAR(r.mean, 0.5, kEps);
	EXPECT_DOUBLE_EQ(r.weight, 4.0);
}

TEST(Metering, RectangleSelectsPixelsWhoseCentresAreInside)
{
	/* 4×4: pixel centres at 0.125, 0.375, 0.625, 0.875. The rect
	 * [0.25, 0.75)² holds columns and rows 1 and 2: values 20, 24, 36, 40
	 * → mean 120 / 4 = 30 → 30 / 255. */
	const Gray8Image img = ramp4x4();
	MeteringResult r = meter(img.view(), rectangle(0.25, 0.25, 0.5, 0.5));
	EXPECT_NEAR(r.mean, 30.0 / 255.0, kEps);
	EXPECT_DOUBLE_EQ(r.weight, 4.0);

	/* The top-left quarter [0, 0.5)²: 0, 4, 16, 20 → 10 / 255. */
	r = meter(img.view(), rectangle(0.0, 0.0, 0.5, 0.5));
	EXPECT_NEAR(r.mean, 10.0 / 255.0, kEps);
	EXPECT_DOUBLE_EQ(r.weight, 4.0);

	/* The bottom row [0, 1) × [0.75, 1): 48, 52, 56, 60 → 54 / 255. */
	r = meter(img.view(), rectangle(0.0, 0.75, 1.0, 0.25));
	EXPECT_NEAR(r.mean, 54.0 / 255.0, kEps);
	EXPECT_DOUBLE_EQ(r.weight, 4.0);
}

TEST(Metering, RectangleEdgesOnPixelCentres)
{
	/* 10×1, value 10·i. Centres are at (i + 0.5)/10. [0.25, 0.75) contains
	 * the centres 0.25 (i = 2) … 0.65 (i = 6) but not 0.75 (i = 7):
	 * (20 + 30 + 40 + 50 + 60) / 5 = 40. */
	Gray8Image img(10, 1);
	for (int i = 0; i < 10; i++)
		img.at(i, 0) = static_cast<std::uint8_t>(10 * i);
	MeteringResult r = meter(img.view(), rectangle(0.25, 0.0, 0.5, 1.0));
	EXPECT_NEAR(r.mean, 40.0 / 255.0, kEps);
	EXPECT_DOUBLE_EQ(r.weight, 5.0);

	/* [0.3, 0.7): centres 0.35 … 0.65, i = 3 … 6 → (30+40+50+60)/4 = 45. */
	r = meter(img.view(), rectangle(0.3, 0.0, 0.4, 1.0));
	EXPECT_NEAR(r.mean, 45.0 / 255.0, kEps);
	EXPECT_DOUBLE_EQ(r.weight, 4.0);

	/* [0.27, 0.67): pixel 2 (centre 0.25) is partly covered but its centre
	 * is outside; i = 3 … 6 again → 45. */
	r = meter(img.view(), rectangle(0.27, 0.0, 0.4, 1.0));
	EXPECT_NEAR(r.mean, 45.0 / 255.0, kEps);
	EXPECT_DOUBLE_EQ(r.weight, 4.0);
}

TEST(Metering, SubPixelRectangleStillMetersOnePixel)
{
	/* [0.51, 0.52)² contains no pixel centre of a 4×4 image; it lies in
	 * pixel floor(0.515 · 4) = 2 on both axes: value 16·2 + 4·2 = 40. */
	const Gray8Image img = ramp4x4();
	MeteringResult r = meter(img.view(), rectangle(0.51, 0.51, 0.01, 0.01));
	EXPECT_DOUBLE_EQ(r.weight, 1.0);
	EXPECT_NEAR(r.mean, 40.0 / 255.0, kEps);

	/* A thin vertical strip in column 3 ([0.8, 0.81) → floor(3.22) = 3),
	 * all rows: 12, 28, 44, 60 → 36. */
	r = meter(img.view(), rectangle(0.8, 0.0, 0.01, 1.0));
	EXPECT_DOUBLE_EQ(r.weight, 4.0);
	EXPECT_NEAR(r.mean, 36.0 / 255.0, kEps);

	/* [0.48, 0.53)² straddles the border of pixels 1 and 2 (at 0.5) and
	 * holds no centre: it meters the pixel holding its middle, 0.505 · 4
	 * = 2.02 → pixel 2 on both axes → 40. */
	r = meter(img.view(), rectangle(0.48, 0.48, 0.05, 0.05));
	EXPECT_DOUBLE_EQ(r.weight, 1.0);
	EXPECT_NEAR(r.mean, 40.0 / 255.0, kEps);
}

TEST(Metering, CentreWeightedFavoursTheCentre)
{
	/*
	 * 32×32, black except a bright (200) centre square of 16×16 pixels
	 * (8 … 23). Full frame: 200 · 256 / 1024 / 255 = 0.196078.
	 * Centre-weighted: 16×16 cells of 2×2 pixels, the bright square is
	 * cells 4 … 11 on both axes. The Gaussian is separable, g(c) =
	 * exp(−((c − 7.5)/16)² / (2 · 0.25²)): Σ_{0..15} g = 9.575933,
	 * Σ_{4..11} g = 6.857677, so mean = 200/255 · (6.857677/9.575933)²
	 * = 200/255 · 0.512852 = 0.402237.
	 */
	Gray8Image img(32, 32);
	for (int y = 8; y < 24; y++)
		for (int x = 8; x < 24; x++)
			img.at(x, y) = 200;
	const MeteringResult full = meter(img.view(), full_frame());
	const MeteringResult cw = meter(img.view(), centre_weighted());
	EXPECT_NEAR(full.mean, 200.0 / 255.0 / 4.0, kEps);
	EXPECT_NEAR(cw.mean, 0.402237, 1e-5);
	EXPECT_GT(cw.mean, full.mean);
	EXPECT_GT(cw.weight, 0.0);

	/* The inverse scene (bright border, dark centre) meters darker than
	 * the full frame: 200 · 768/1024/255 = 0.588235 vs 200/255 · 0.487148. */
	for (int y = 0; y < 32; y++)
		for (int x = 0; x < 32; x++)
			img.at(x, y) = static_cast<std::uint8_t>(img.at(x, y) ? 0 : 200);
	const MeteringResult full_inv = meter(img.view(), full_frame());
	const MeteringResult cw_inv = meter(img.view(), centre_weighted());
	EXPECT_NEAR(full_inv.mean, 0.75 * 200.0 / 255.0, kEps);
	EXPECT_NEAR(cw_inv.mean, 200.0 / 255.0 * (1.0 - 0.512852), 1e-5);
	EXPECT_LT(cw_inv.mean, full_inv.mean);
}

TEST(Metering, CentreWeightedMaskIsAGaussian)
{
	/* σ = ¼ side: the cell centres (c + 0.5)/16 − 0.5; corner cell 0:
	 * dx = dy = −15/32 → w = exp(−2 · (15/32)² / 0.125) = exp(−3.515625). */
	const WeightMask m = WeightMask::centre_weighted();
	ASSERT_TRUE(m.valid());
	ASSERT_EQ(m.cols, 16);
	ASSERT_EQ(m.rows, 16);
	ASSERT_EQ(m.weights.size(), 256u);
	EXPECT_NEAR(m.weights[0], std::exp(-3.515625), 1e-6);
	/* Cell (7, 7): dx = dy = −1/32 → exp(−2/1024/0.125) = exp(−0.015625). */
	EXPECT_NEAR(m.weights[7 * 16 + 7], std::exp(-0.015625), 1e-6);
	/* Symmetric about the centre. */
	EXPECT_FLOAT_EQ(m.weights[3 * 16 + 5], m.weights[12 * 16 + 10]);
}

TEST(Metering, MaskWeightsCells)
{
	/* 4×2 image, left half 100, right half 200. */
	Gray8Image img(4, 2);
	for (int y = 0; y < 2; y++)
		for (int x = 0; x < 4; x++)
			img.at(x, y) = x < 2 ? 100 : 200;

	/* 2×1 mask {1, 0}: only the left half → 100/255, weight 4 pixels · 1. */
	MeteringResult r = meter(img.view(), mask(2, 1, {1.0f, 0.0f}));
	EXPECT_NEAR(r.mean, 100.0 / 255.0, kEps);
	EXPECT_DOUBLE_EQ(r.weight, 4.0);

	/* {0, 1}: only the right half → 200/255. */
	r = meter(img.view(), mask(2, 1, {0.0f, 1.0f}));
	EXPECT_NEAR(r.mean, 200.0 / 255.0, kEps);

	/* {1, 3}: (1 · 100 + 3 · 200) / 4 = 175 → 175/255; weight 4 + 12 = 16. */
	r = meter(img.view(), mask(2, 1, {1.0f, 3.0f}));
	EXPECT_NEAR(r.mean, 175.0 / 255.0, kEps);
	EXPECT_DOUBLE_EQ(r.weight, 16.0);

	/* 1×2 mask {0, 1}: bottom row only: (100 + 100 + 200 + 200) / 4 = 150. */
	r = meter(img.view(), mask(1, 2, {0.0f, 1.0f}));
	EXPECT_NEAR(r.mean, 150.0 / 255.0, kEps);
	EXPECT_DOUBLE_EQ(r.weight, 4.0);
}

TEST(Metering, MaskWeightsSaturatedAndDarkShares)
{
	/* 4×1 {255, 255, 0, 128}, 2×1 mask {1, 3}. Weighted count 1·2 + 3·2 = 8.
	 * Saturated: 1 · 2 → 2/8 = 0.25; dark: 3 · 1 → 3/8 = 0.375;
	 * mean (1 · 510 + 3 · 128) / (8 · 255) = 894 / 2040. */
	Gray8Image img(4, 1);
	img.at(0, 0) = 255;
	img.at(1, 0) = 255;
	img.at(2, 0) = 0;
	img.at(3, 0) = 128;
	const MeteringResult r = meter(img.view(), mask(2, 1, {1.0f, 3.0f}));
	EXPECT_NEAR(r.saturated_fraction, 0.25, kEps);
	EXPECT_NEAR(r.dark_fraction, 0.375, kEps);
	EXPECT_NEAR(r.mean, 894.0 / 2040.0, kEps);
}

TEST(Metering, MaskFinerThanTheImageIsResampled)
{
	/* 4×1 image {0, 0, 0, 255} under an 8×1 mask {0,0,0,0,0,0,1,1}: each
	 * pixel takes the cell under its centre (pixel c → cell 2c+1), so only
	 * the last pixel weighs: mean 255/255 = 1. */
	Gray8Image img(4, 1);
	img.at(3, 0) = 255;
	const MeteringResult r =
		meter(img.view(), mask(8, 1, {0, 0, 0, 0, 0, 0, 1.0f, 1.0f}));
	EXPECT_DOUBLE_EQ(r.weight, 1.0);
	EXPECT_NEAR(r.mean, 1.0, kEps);

	/* Centre-weighted (16×16 cells) on a 4×4 image still meters. */
	Gray8Image small(4, 4);
	for (auto &b : small.data)
		b = 51;
	EXPECT_NEAR(meter(small.view(), centre_weighted()).mean, 0.2, kEps);
}

TEST(Metering, InvalidInputsMeterNothing)
{
	Gray8Image img(4, 4);
	for (auto &b : img.data)
		b = 128;
	const double nan = std::numeric_limits<double>::quiet_NaN();
	auto expect_nothing = [](const MeteringResult &r, const char *what) {
		EXPECT_EQ(r.weight, 0.0) << what;
		EXPECT_EQ(r.mean, 0.0) << what;
	};

	/* Sanity: the same image meters fine. */
	ASSERT_GT(meter(img.view(), full_frame()).weight, 0.0);

	expect_nothing(meter(img.view(), rectangle(0.2, 0.2, 0.0, 0.5)), "zero width");
	expect_nothing(meter(img.view(), rectangle(0.2, 0.2, 0.5, -0.1)), "negative height");
	expect_nothing(meter(img.view(), rectangle(0.8, 0.0, 0.5, 0.5)), "past the right edge");
	expect_nothing(meter(img.view(), rectangle(-0.1, 0.0, 0.5, 0.5)), "negative x");
	expect_nothing(meter(img.view(), rectangle(nan, 0.0, 0.5, 0.5)), "NaN x");

	expect_nothing(meter(img.view(), mask(2, 1, {1.0f, 1.0f, 1.0f})), "wrong weight count");
	expect_nothing(meter(img.view(), mask(0, 1, {})), "no cells");
	expect_nothing(meter(img.view(), mask(2, 1, {1.0f, -1.0f})), "negative weight");
	expect_nothing(meter(img.view(), mask(2, 1, {0.0f, 0.0f})), "no weight at all");
	expect_nothing(meter(img.view(), mask(2, 1, {1.0f, std::nanf("")})), "NaN weight");

	expect_nothing(meter(ImageView{}, full_frame()), "no memory");
	expect_nothing(meter(ImageView::gray8(img.data.data(), 4, 4, 3), full_frame()),
		       "stride shorter than a row");
	expect_nothing(meter(ImageView::gray16(img.data.data(), 2, 2, 4, 17), full_frame()),
		       "bit depth 17");
}

TEST(Metering, ValidityOfMaskAndRect)
{
	std::string error;
	EXPECT_FALSE((WeightMask{2, 1, {1.0f}}).valid(&error));
	EXPECT_FALSE(error.empty());
	EXPECT_TRUE((WeightMask{2, 1, {0.0f, 2.0f}}).valid());

	error.clear();
	EXPECT_FALSE((NormalizedRect{0.5, 0.5, 0.6, 0.1}).valid(&error));
	EXPECT_NE(error.find("0.5,0.5,0.6,0.1"), std::string::npos) << error;
	EXPECT_TRUE((NormalizedRect{0.0, 0.0, 1.0, 1.0}).valid());
}

TEST(NormalizedRect, ParseAcceptsFourNumbers)
{
	NormalizedRect r{0.1, 0.2, 0.3, 0.4};
	std::string error;
	ASSERT_TRUE(NormalizedRect::parse("0.25,0.25,0.5,0.5", &r, &error)) << error;
	EXPECT_DOUBLE_EQ(r.x, 0.25);
	EXPECT_DOUBLE_EQ(r.y, 0.25);
	EXPECT_DOUBLE_EQ(r.width, 0.5);
	EXPECT_DOUBLE_EQ(r.height, 0.5);
	EXPECT_EQ(r.to_string(), "0.25,0.25,0.5,0.5");

	ASSERT_TRUE(NormalizedRect::parse("0,0,1,1", &r, &error)) << error;
	EXPECT_DOUBLE_EQ(r.x, 0.0);
	EXPECT_DOUBLE_EQ(r.width, 1.0);
}

TEST(NormalizedRect, ParseRejectsBadTextAndKeepsOldValue)
{
	const char *bad[] = {
		"1,2,3",                 /* three numbers */
		"a,b,c,d",               /* not numbers */
		"0.5,0.5,0.6,0.1",       /* x + width = 1.1: outside the frame */
		"0.1,0.5,0.2,0.6",       /* y + height = 1.1 */
		"-0.1,0.25,0.5,0.5",     /* negative x */
		"0.25,0.25,-0.5,0.5",    /* negative width */
		"0.25,0.25,0,0.5",       /* zero width */
		"nan,0.25,0.5,0.5",      /* NaN */
		"0.25,0.25,0.5,nan",     /* NaN */
		"inf,0.25,0.5,0.5",      /* infinite */
		"0.25,0.25,0.5,0.5x",    /* trailing junk */
		"0.25,0.25,0.5,0.5,0.1", /* a fifth number */
		"0.25;0.25;0.5;0.5",     /* wrong separator */
		"",                      /* empty */
		"1,2,3,4",               /* numbers, but far outside */
	};
	for (const char *text : bad) {
		NormalizedRect r{0.1, 0.2, 0.3, 0.4};
		std::string error;
		EXPECT_FALSE(NormalizedRect::parse(text, &r, &error)) << "\"" << text << "\"";
		EXPECT_FALSE(error.empty()) << "\"" << text << "\"";
		EXPECT_EQ(r.x, 0.1) << "\"" << text << "\"";
		EXPECT_EQ(r.y, 0.2) << "\"" << text << "\"";
		EXPECT_EQ(r.width, 0.3) << "\"" << text << "\"";
		EXPECT_EQ(r.height, 0.4) << "\"" << text << "\"";
		/* No error string requested: still false, no crash. */
		EXPECT_FALSE(NormalizedRect::parse(text, &r));
	}
}

namespace {

/* A scene of 4×4 blocks of grey levels, rendered at 4 · pixels_per_block pixels per side
 * by repeating each block value. */
Gray8Image render_blocks(int pixels_per_block)
{
	static const std::uint8_t kBlocks[4][4] = {
		{10, 40, 70, 100},
		{30, 250, 200, 60},
		{90, 180, 220, 20},
		{0, 120, 160, 255},
	};
	const int n = 4 * pixels_per_block;
	Gray8Image img(n, n);
	for (int y = 0; y < n; y++)
		for (int x = 0; x < n; x++)
			img.at(x, y) = kBlocks[y / pixels_per_block][x / pixels_per_block];
	return img;
}

} /* namespace */

TEST(Metering, ResolutionIndependent)
{
	/*
	 * The same scene at 16×16 and 64×64 (and a Bayer sensor of 128×128
	 * whose cells are uniform, i.e. a 64×64 luma image) meters the same
	 * under every mode. Full frame by hand: the 16 block values sum to
	 * 1805 → 1805 / 16 / 255 = 0.442402. The central rect is the 4 middle
	 * blocks: (250 + 200 + 180 + 220) / 4 = 212.5 → 212.5 / 255.
	 */
	const Gray8Image small = render_blocks(4);
	const Gray8Image large = render_blocks(16);

	std::vector<std::uint8_t> bayer(128 * 128);
	for (int y = 0; y < 128; y++)
		for (int x = 0; x < 128; x++)
			bayer[static_cast<std::size_t>(y * 128 + x)] =
				large.at(x / 2, y / 2);
	const ImageView bayer_view = ImageView::packed(PixelFormat::Bayer8, bayer.data(), 128, 128, 128);

	const MeteringSpec specs[] = {full_frame(), rectangle(0.25, 0.25, 0.5, 0.5),
				      centre_weighted(), mask(2, 2, {1.0f, 2.0f, 3.0f, 4.0f})};
	for (const MeteringSpec &spec : specs) {
		const MeteringResult a = meter(small.view(), spec);
		const MeteringResult b = meter(large.view(), spec);
		const MeteringResult c = meter(bayer_view, spec);
		ASSERT_GT(a.weight, 0.0);
		EXPECT_NEAR(a.mean, b.mean, 1e-12) << static_cast<int>(spec.mode);
		EXPECT_NEAR(a.mean, c.mean, 1e-12) << static_cast<int>(spec.mode);
		EXPECT_NEAR(a.saturated_fraction, b.saturated_fraction, 1e-12);
		EXPECT_NEAR(a.dark_fraction, b.dark_fraction, 1e-12);
	}
	EXPECT_NEAR(meter(small.view(), full_frame()).mean, 1805.0 / 16.0 / 255.0, kEps);
	EXPECT_NEAR(meter(large.view(), rectangle(0.25, 0.25, 0.5, 0.5)).mean, 212.5 / 255.0, kEps);
}

/*
 * Packed RGB and Bayer rows go through vectorised byte kernels
 * (src/luma_rows.cpp); ImageView::luma_row()'s scalar loop, which
 * set_reference_kernels(true) puts back into meter(), is the reference:
 * the same lumas, so the same sums, to the bit. Random bytes (clipped and
 * black ones among them), widths around the kernels' 32-pixel steps, padded
 * strides and an unaligned start.
 */
TEST(Metering, PackedAndBayerRowsMatchTheReference)
{
	const PixelFormat formats[] = {PixelFormat::Rgb24,  PixelFormat::Bgr24,
				       PixelFormat::Rgbx32, PixelFormat::Bgrx32,
				       PixelFormat::Xrgb32, PixelFormat::Xbgr32,
				       PixelFormat::Bayer8};
	std::uint32_t state = 18;
	auto next_byte = [&] {
		state = state * 1664525u + 1013904223u;
		return static_cast<std::uint8_t>(state >> 24);
	};
	const MeteringSpec specs[] = {full_frame(), rectangle(0.2, 0.3, 0.5, 0.4),
				      centre_weighted()};
	for (const PixelFormat format : formats) {
		const int bpp = format == PixelFormat::Bayer8	 ? 1 :
				format == PixelFormat::Rgb24 || format == PixelFormat::Bgr24 ? 3 :
												 4;
		for (const int width : {4, 31, 33, 34, 35, 66, 97, 131, 1920}) {
			const int height = 6;
			const int stride = (width + 1) * bpp + 5; /* one more pixel: the crop below */
			std::vector<std::uint8_t> data(static_cast<std::size_t>(stride) * height);
			for (std::uint8_t &b : data)
				b = next_byte();
			const ImageView whole = ImageView::packed(format, data.data(), width + 1,
								  height, stride);
			/* Bayer crops keep whole cells: start at 2 there. */
			const ImageView views[] = {
				whole, whole.crop(format == PixelFormat::Bayer8 ? 2 : 1, 0, width, height)};
			for (const ImageView &v : views) {
				std::vector<std::uint16_t> reference(static_cast<std::size_t>(v.luma_width()));
				std::vector<std::uint8_t> fast(reference.size() + 1, 0xa5);
				for (int y = 0; y < v.luma_height(); y++) {
					v.luma_row(y, reference.data());
					ASSERT_TRUE(luma_row8(v, y, fast.data()));
					for (std::size_t x = 0; x < reference.size(); x++)
						ASSERT_EQ(fast[x], reference[x])
							<< "format " << static_cast<int>(format) << ", width "
							<< v.width << ", row " << y << ", x " << x;
					EXPECT_EQ(fast.back(), 0xa5) << "wrote past the row";
				}
				for (const MeteringSpec &spec : specs) {
					const MeteringResult a = meter(v, spec);
					set_reference_kernels(true);
					const MeteringResult b = meter(v, spec);
					set_reference_kernels(false);
					ASSERT_GT(a.weight, 0.0);
					EXPECT_EQ(a.mean, b.mean) << static_cast<int>(format) << " " << v.width;
					EXPECT_EQ(a.saturated_fraction, b.saturated_fraction);
					EXPECT_EQ(a.dark_fraction, b.dark_fraction);
					EXPECT_EQ(a.weight, b.weight);
				}
			}
		}
	}
	/* The gray formats are not theirs. */
	std::uint8_t gray[4] = {};
	std::uint8_t out[2] = {};
	EXPECT_FALSE(luma_row8(ImageView::gray8(gray, 2, 2, 2), 0, out));
	EXPECT_FALSE(luma_row8(ImageView::gray16(gray, 1, 2, 2, 12), 0, out));
}
