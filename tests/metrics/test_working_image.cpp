/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * The working image: luma of every layout scaled by its real range, the
 * integer area factor, clipped and dark shares at full resolution, buffer
 * reuse, and agreement with OpenCV's area resize.
 */
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "autoexposure/metrics/reference_kernels.h"
#include "autoexposure/metrics/working_image.h"

using namespace autoexposure;

namespace {

WorkingImage make(const ImageView &v, int target_width)
{
	WorkingImage w;
	EXPECT_TRUE(make_working_image(v, target_width, &w));
	return w;
}

/* A 16-bit sample as little-endian bytes, independent of the host's byte order. */
void put16(std::vector<std::uint8_t> &buf, std::size_t offset, std::uint16_t value)
{
	buf[offset] = static_cast<std::uint8_t>(value & 0xFF);
	buf[offset + 1] = static_cast<std::uint8_t>(value >> 8);
}

} /* namespace */

/*
 * 4×4 GRAY8 to 2 wide: factor 2, each output the mean of a 2×2 block / 255.
 *   10  20 | 255 255        block means: (10+20+30+40)/4 = 25 → 25/255 = 0.098039
 *   30  40 | 255 255                     255 → 1
 *   ---------------          (0+0+0+4)/4 = 1 → 0.003922, (100+110+120+130)/4 = 115 → 0.450980
 *    0   0 | 100 110
 *    0   4 | 120 130
 * Clipped (≥ ⌈0.98 · 255⌉ = 250): 4 of 16; dark (≤ ⌊0.02 · 255⌋ = 5): 0, 0, 0, 4,
 * so 4 of 16.
 */
TEST(WorkingImage, AreaMeanByHand)
{
	const int stride = 7; /* padding bytes of 255 must not be read */
	std::vector<std::uint8_t> px(static_cast<std::size_t>(stride * 4), 255);
	const std::uint8_t rows[4][4] = {
		{10, 20, 255, 255}, {30, 40, 255, 255}, {0, 0, 100, 110}, {0, 4, 120, 130}};
	for (int y = 0; y < 4; y++)
		for (int x = 0; x < 4; x++)
			px[static_cast<std::size_t>(y * stride + x)] = rows[y][x];

	const WorkingImage w = make(ImageView::gray8(px.data(), 4, 4, stride), 2);
	ASSERT_EQ(w.luma.type(), CV_32FC1);
	ASSERT_EQ(w.luma.cols, 2);
	ASSERT_EQ(w.luma.rows, 2);
	EXPECT_NEAR(w.luma.at<float>(0, 0), 25.0 / 255.0, 1e-7);
	EXPECT_NEAR(w.luma.at<float>(0, 1), 1.0, 1e-7);
	EXPECT_NEAR(w.luma.at<float>(1, 0), 1.0 / 255.0, 1e-7);
	EXPECT_NEAR(w.luma.at<float>(1, 1), 115.0 / 255.0, 1e-7);
	EXPECT_DOUBLE_EQ(w.saturated_fraction, 4.0 / 16.0);
	EXPECT_DOUBLE_EQ(w.dark_fraction, 4.0 / 16.0);
	EXPECT_EQ(w.source_width, 4);
	EXPECT_EQ(w.source_height, 4);
}

/* f the smallest factor with ⌊width / f⌋ ≤ target; never upsampled; 0 = full size. */
TEST(WorkingImage, FactorRounding)
{
	std::vector<std::uint8_t> px(1280 * 800, 77);
	const ImageView v = ImageView::gray8(px.data(), 1280, 800, 1280);
	const struct {
		int target, width, height;
	} cases[] = {
		{320, 320, 200}, /* 4 */
		{300, 256, 160}, /* 4.27 → 5: never wider than the target */
		{319, 256, 160}, /* 4.01 → 5 */
		{426, 426, 266}, /* 3: 1280/3, 800/3, the target exactly */
		{425, 320, 200}, /* 3.01 → 4 */
		{500, 426, 266}, /* 2.56 → 3 */
		{0, 1280, 800},
		{-5, 1280, 800},
		{2000, 1280, 800}, /* 0.64 → 1 */
		{1, 1, 1},         /* 1280, capped by the height: 800 */
	};
	for (const auto &c : cases) {
		const WorkingImage w = make(v, c.target);
		EXPECT_EQ(w.luma.cols, c.width) << "target " << c.target;
		EXPECT_EQ(w.luma.rows, c.height) << "target " << c.target;
		EXPECT_NEAR(w.luma.at<float>(0, 0), 77.0 / 255.0, 1e-7);
	}
}

/* 752×480 (a common machine-vision size) at the default 320: factor 3, 250 px, not 376. */
TEST(WorkingImage, NeverWiderThanTheTarget)
{
	std::vector<std::uint8_t> px(752 * 480, 77);
	const WorkingImage w = make(ImageView::gray8(px.data(), 752, 480, 752), 320);
	EXPECT_EQ(w.luma.cols, 250);
	EXPECT_EQ(w.luma.rows, 160);
	for (int target = 1; target <= 800; target += 7) {
		const WorkingImage t = make(ImageView::gray8(px.data(), 752, 480, 752), target);
		/* The smallest factor that is not wider, by search; capped by the height. */
		int factor = 1;
		while (752 / factor > target)
			factor++;
		factor = std::min(factor, 480);
		EXPECT_EQ(t.luma.cols, 752 / factor) << "target " << target;
		EXPECT_EQ(t.luma.rows, 480 / factor) << "target " << target;
	}
}

/*
 * A 1-pixel checkerboard of 0 and 255 averages to 0.5 everywhere at factor
 * 2, yet half the frame is clipped and half black: the shares must come
 * from the full resolution.
 */
TEST(WorkingImage, ClippingCountedAtFullResolution)
{
	std::vector<std::uint8_t> px(64 * 40);
	for (int y = 0; y < 40; y++)
		for (int x = 0; x < 64; x++)
			px[static_cast<std::size_t>(y * 64 + x)] = ((x + y) % 2) ? 255 : 0;
	const WorkingImage w = make(ImageView::gray8(px.data(), 64, 40, 64), 32);
	ASSERT_EQ(w.luma.cols, 32);
	double lo, hi;
	cv::minMaxLoc(w.luma, &lo, &hi);
	EXPECT_NEAR(lo, 0.5, 1e-7);
	EXPECT_NEAR(hi, 0.5, 1e-7);
	EXPECT_DOUBLE_EQ(w.saturated_fraction, 0.5);
	EXPECT_DOUBLE_EQ(w.dark_fraction, 0.5);

	/* 5×5 at factor 2 drops the last row and column from the image (2×2)
	 * but not from the counts: 9 clipped pixels of 25. */
	std::vector<std::uint8_t> edge(25, 128);
	for (int i = 0; i < 5; i++) {
		edge[static_cast<std::size_t>(4 * 5 + i)] = 255;
		edge[static_cast<std::size_t>(i * 5 + 4)] = 255;
	}
	const WorkingImage e = make(ImageView::gray8(edge.data(), 5, 5, 5), 3); /* 5/2 ≤ 3 */
	ASSERT_EQ(e.luma.cols, 2);
	ASSERT_EQ(e.luma.rows, 2);
	EXPECT_NEAR(e.luma.at<float>(1, 1), 128.0 / 255.0, 1e-7);
	EXPECT_DOUBLE_EQ(e.saturated_fraction, 9.0 / 25.0);
	EXPECT_DOUBLE_EQ(e.dark_fraction, 0.0);
}

/*
 * 12-bit samples in 16-bit words: scaled by 4095, not 65535 and not clipped
 * to 8 bits. Codes 0..3 stay distinct; 4095 is white; bits above the depth
 * clip to white. Clipped ≥ ⌈0.98 · 4095⌉ = 4014, dark ≤ ⌊0.02 · 4095⌋ = 81.
 */
TEST(WorkingImage, Gray16UsesTheRealBitDepth)
{
	const std::uint16_t samples[6] = {1, 2, 3, 2048, 4095, 65535};
	const int stride = 6 * 2 + 4;
	std::vector<std::uint8_t> px(static_cast<std::size_t>(stride), 0xEE);
	for (int x = 0; x < 6; x++)
		put16(px, static_cast<std::size_t>(2 * x), samples[x]);

	const WorkingImage w = make(ImageView::gray16(px.data(), 6, 1, stride, 12), 0);
	ASSERT_EQ(w.luma.cols, 6);
	EXPECT_NEAR(w.luma.at<float>(0, 0), 1.0 / 4095.0, 1e-9);
	EXPECT_NEAR(w.luma.at<float>(0, 1), 2.0 / 4095.0, 1e-9);
	EXPECT_NEAR(w.luma.at<float>(0, 2), 3.0 / 4095.0, 1e-9);
	EXPECT_NEAR(w.luma.at<float>(0, 3), 2048.0 / 4095.0, 1e-7);
	EXPECT_NEAR(w.luma.at<float>(0, 4), 1.0, 1e-7);
	EXPECT_NEAR(w.luma.at<float>(0, 5), 1.0, 1e-7);
	EXPECT_DOUBLE_EQ(w.saturated_fraction, 2.0 / 6.0);
	EXPECT_DOUBLE_EQ(w.dark_fraction, 3.0 / 6.0);

	/* A full 16-bit frame, and an unaligned view (read through luma_row()). */
	std::vector<std::uint8_t> full(2 * 2 * 2 + 1);
	for (int i = 0; i < 4; i++)
		put16(full, static_cast<std::size_t>(1 + 2 * i),
		      static_cast<std::uint16_t>(1000 * (i + 1)));
	const WorkingImage u = make(ImageView::gray16(full.data() + 1, 2, 2, 4, 16), 1);
	ASSERT_EQ(u.luma.cols, 1);
	/* (1000 + 2000 + 3000 + 4000) / 4 / 65535 */
	EXPECT_NEAR(u.luma.at<float>(0, 0), 2500.0 / 65535.0, 1e-8);
}

/* Bayer: each 2×2 cell is one luma pixel; packed RGB: BT.601 luma. */
TEST(WorkingImage, BayerAndPackedRgb)
{
	/* 4×2 sensor pixels → 2×1 luma: (10 + 20 + 30 + 40) / 4 = 25, (200·4) / 4 = 200. */
	const std::uint8_t bayer[8] = {10, 20, 200, 200, 30, 40, 200, 200};
	const WorkingImage b = make(ImageView::packed(PixelFormat::Bayer8, bayer, 4, 2, 4), 0);
	ASSERT_EQ(b.luma.cols, 2);
	ASSERT_EQ(b.luma.rows, 1);
	EXPECT_NEAR(b.luma.at<float>(0, 0), 25.0 / 255.0, 1e-7);
	EXPECT_NEAR(b.luma.at<float>(0, 1), 200.0 / 255.0, 1e-7);
	/* The source size is the luma's, half the sensor's. */
	EXPECT_EQ(b.source_width, 2);
	EXPECT_EQ(b.source_height, 1);

	/* One pure red and one white RGB pixel: (77 · 255 + 128) >> 8 = 77, 255. */
	const std::uint8_t rgb[6] = {255, 0, 0, 255, 255, 255};
	const WorkingImage c = make(ImageView::packed(PixelFormat::Rgb24, rgb, 2, 1, 6), 0);
	EXPECT_NEAR(c.luma.at<float>(0, 0), 77.0 / 255.0, 1e-7);
	EXPECT_NEAR(c.luma.at<float>(0, 1), 1.0, 1e-7);
	EXPECT_DOUBLE_EQ(c.saturated_fraction, 0.5);
}

TEST(WorkingImage, InvalidViewLeavesOutEmpty)
{
	std::vector<std::uint8_t> px(16, 100);
	WorkingImage w = make(ImageView::gray8(px.data(), 4, 4, 4), 2);
	ASSERT_FALSE(w.luma.empty());
	EXPECT_FALSE(make_working_image(ImageView::gray8(nullptr, 4, 4, 4), 2, &w));
	EXPECT_TRUE(w.luma.empty());
	EXPECT_EQ(w.source_width, 0);
	EXPECT_FALSE(make_working_image(ImageView::gray8(px.data(), 4, 4, 2), 2, &w));
	EXPECT_FALSE(make_working_image(ImageView::gray16(px.data(), 2, 2, 4, 17), 2, &w));
}

/* The second call of the same size writes into the same buffer. */
TEST(WorkingImage, ReusesBuffers)
{
	std::vector<std::uint8_t> a(640 * 400, 10), b(640 * 400, 200);
	WorkingImage w;
	ASSERT_TRUE(make_working_image(ImageView::gray8(a.data(), 640, 400, 640), 320, &w));
	const float *buffer = w.luma.ptr<float>(0);
	ASSERT_TRUE(make_working_image(ImageView::gray8(b.data(), 640, 400, 640), 320, &w));
	EXPECT_EQ(w.luma.ptr<float>(0), buffer);
	EXPECT_NEAR(w.luma.at<float>(199, 319), 200.0 / 255.0, 1e-7);
}

/* Same numbers as cv::resize(INTER_AREA) at integer factors, 8 and 16 bits. */
TEST(WorkingImage, MatchesOpenCvAreaResize)
{
	cv::Mat f8(800, 1280, CV_8U);
	cv::randu(f8, 0, 256);
	cv::Mat f16(800, 1280, CV_16U);
	cv::randu(f16, 0, 4096);

	for (int target : {640, 320, 160}) {
		const int factor = 1280 / target;
		cv::Mat ref8, ref16;
		cv::Mat f8f, f16f;
		f8.convertTo(f8f, CV_32F, 1.0 / 255.0);
		f16.convertTo(f16f, CV_32F, 1.0 / 4095.0);
		cv::resize(f8f, ref8, cv::Size(1280 / factor, 800 / factor), 0, 0, cv::INTER_AREA);
		cv::resize(f16f, ref16, cv::Size(1280 / factor, 800 / factor), 0, 0, cv::INTER_AREA);

		const WorkingImage w8 = make(ImageView::gray8(f8.data, 1280, 800, f8.step), target);
		const WorkingImage w16 =
			make(ImageView::gray16(f16.data, 1280, 800, f16.step, 12), target);
		ASSERT_EQ(w8.luma.size(), ref8.size());
		EXPECT_LT(cv::norm(w8.luma, ref8, cv::NORM_INF), 1e-6) << "target " << target;
		EXPECT_LT(cv::norm(w16.luma, ref16, cv::NORM_INF), 1e-6) << "target " << target;
	}
}

/*
 * GRAY8 at factor 2 has its own two-row path; the same samples as GRAY16
 * with 8 significant bits take the general column-sum path with the same
 * range (255): both must give the same floats to the bit and the same
 * shares, also with an odd last row and column left out of the blocks.
 */
TEST(WorkingImage, Gray8HalvingMatchesTheGeneralPath)
{
	for (const cv::Size size : {cv::Size(640, 480), cv::Size(641, 481), cv::Size(2, 3)}) {
		cv::Mat f8(size, CV_8U);
		cv::randu(f8, 0, 256);
		f8.row(0).setTo(255); /* clipped and dark samples, also in the left-out row */
		f8.row(size.height - 1).setTo(0);
		cv::Mat f16;
		f8.convertTo(f16, CV_16U);
		const int target = size.width / 2;
		const WorkingImage w8 =
			make(ImageView::gray8(f8.data, f8.cols, f8.rows, f8.step), target);
		const WorkingImage w16 =
			make(ImageView::gray16(f16.data, f16.cols, f16.rows, f16.step, 8), target);
		ASSERT_EQ(w8.luma.cols, size.width / 2);
		ASSERT_EQ(w8.luma.size(), w16.luma.size());
		EXPECT_EQ(cv::norm(w8.luma, w16.luma, cv::NORM_INF), 0.0) << size;
		EXPECT_EQ(w8.saturated_fraction, w16.saturated_fraction) << size;
		EXPECT_EQ(w8.dark_fraction, w16.dark_fraction) << size;
		EXPECT_GT(w8.saturated_fraction, 0.0);
		EXPECT_GT(w8.dark_fraction, 0.0);
	}
}

/* Packed RGB and Bayer frames through the byte kernels and 16-bit column
 * sums give the reference path's (luma_row(), 32-bit sums) working image to
 * the bit, at factors 1, 2, 3, 5 and 9. */
TEST(WorkingImage, PackedAndBayerMatchTheReference)
{
	const struct {
		PixelFormat format;
		int type;
	} layouts[] = {{PixelFormat::Rgb24, CV_8UC3},  {PixelFormat::Bgr24, CV_8UC3},
		       {PixelFormat::Bgrx32, CV_8UC4}, {PixelFormat::Xrgb32, CV_8UC4},
		       {PixelFormat::Bayer8, CV_8UC1}};
	for (const auto &layout : layouts) {
		cv::Mat frame(243, 331, layout.type);
		cv::randu(frame, 0, 256);
		/* Clipped and black samples (whole Bayer cells). */
		frame.rowRange(0, 2).setTo(cv::Scalar::all(255));
		frame.rowRange(2, 4).setTo(cv::Scalar::all(0));
		const ImageView v = ImageView::packed(layout.format, frame.data, frame.cols,
						      frame.rows, frame.step);
		for (const int target : {0, v.luma_width() / 2, v.luma_width() / 3, 40}) {
			const WorkingImage fast = make(v, target);
			set_reference_kernels(true);
			const WorkingImage reference = make(v, target);
			set_reference_kernels(false);
			ASSERT_EQ(fast.luma.size(), reference.luma.size());
			EXPECT_EQ(cv::norm(fast.luma, reference.luma, cv::NORM_INF), 0.0)
				<< static_cast<int>(layout.format) << ", target " << target;
			EXPECT_EQ(fast.saturated_fraction, reference.saturated_fraction);
			EXPECT_EQ(fast.dark_fraction, reference.dark_fraction);
			EXPECT_GT(fast.saturated_fraction, 0.0);
			EXPECT_GT(fast.dark_fraction, 0.0);
		}
	}
}
