/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * ImageView: luma of every pixel layout the core reads, with stride padding,
 * real bit depths and the validity checks.
 */
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <vector>

#include "autoexposure/image_view.h"

using namespace autoexposure;

namespace {

/* Padding bytes are filled with this, so reading them shows up as a wrong value. */
constexpr std::uint8_t kPad = 0xEE;

std::vector<std::uint16_t> luma_row(const ImageView &v, int y)
{
	std::vector<std::uint16_t> out(static_cast<std::size_t>(v.luma_width()), 0xBEEF);
	v.luma_row(y, out.data());
	return out;
}

/* A 16-bit sample as little-endian bytes, independent of the host's byte order. */
void put16(std::vector<std::uint8_t> &buf, std::size_t offset, std::uint16_t value)
{
	buf[offset] = static_cast<std::uint8_t>(value & 0xFF);
	buf[offset + 1] = static_cast<std::uint8_t>(value >> 8);
}

} /* namespace */

TEST(ImageView, Gray8WithStridePadding)
{
	/* 3×2 pixels, 5 bytes per row: two padding bytes after each row. */
	std::vector<std::uint8_t> buf = {
		1, 2, 3, kPad, kPad,
		4, 5, 250, kPad, kPad,
	};
	const ImageView v = ImageView::gray8(buf.data(), 3, 2, 5);
	ASSERT_TRUE(v.valid());
	EXPECT_EQ(v.luma_width(), 3);
	EXPECT_EQ(v.luma_height(), 2);
	EXPECT_EQ(v.luma_max(), 255);
	EXPECT_EQ(luma_row(v, 0), (std::vector<std::uint16_t>{1, 2, 3}));
	EXPECT_EQ(luma_row(v, 1), (std::vector<std::uint16_t>{4, 5, 250}));
}

TEST(ImageView, Gray16FullDepthWithStridePadding)
{
	/* 3×2 pixels of 2 bytes, 8 bytes per row (2 padding bytes). */
	std::vector<std::uint8_t> buf(16, kPad);
	put16(buf, 0, 0);
	put16(buf, 2, 1000);
	put16(buf, 4, 65535);
	put16(buf, 8, 256); /* high byte only: catches a byte-order mix-up (would read 1) */
	put16(buf, 10, 1);
	put16(buf, 12, 40000);
	const ImageView v = ImageView::gray16(buf.data(), 3, 2, 8, 16);
	ASSERT_TRUE(v.valid());
	EXPECT_EQ(v.luma_max(), 65535); /* 2^16 − 1 */
	EXPECT_EQ(luma_row(v, 0), (std::vector<std::uint16_t>{0, 1000, 65535}));
	EXPECT_EQ(luma_row(v, 1), (std::vector<std::uint16_t>{256, 1, 40000}));
}

TEST(ImageView, Gray16TenBitClipsAboveMaximum)
{
	/* 10 bits: max 2^10 − 1 = 1023. 1025 would wrap to 1 (1025 & 1023) and
	 * 0xFFFF to 1023 by masking, 2048 to 0: clipping gives 1023 for all. */
	std::vector<std::uint8_t> buf(2 * 6 + 4, kPad);
	const std::uint16_t in[6] = {0, 512, 1023, 1025, 2048, 0xFFFF};
	for (int i = 0; i < 6; i++)
		put16(buf, 2 * i, in[i]);
	const ImageView v = ImageView::gray16(buf.data(), 6, 1, 16, 10);
	ASSERT_TRUE(v.valid());
	EXPECT_EQ(v.luma_max(), 1023);
	EXPECT_EQ(luma_row(v, 0), (std::vector<std::uint16_t>{0, 512, 1023, 1023, 1023, 1023}));
}

TEST(ImageView, Gray16TwelveBitClipsAboveMaximum)
{
	/* 12 bits: max 4095. 4096 would wrap to 0 and 5000 to 904 (5000 − 4096). */
	std::vector<std::uint8_t> buf(2 * 5, 0);
	const std::uint16_t in[5] = {1, 2048, 4095, 4096, 5000};
	for (int i = 0; i < 5; i++)
		put16(buf, 2 * i, in[i]);
	const ImageView v = ImageView::gray16(buf.data(), 5, 1, 10, 12);
	ASSERT_TRUE(v.valid());
	EXPECT_EQ(v.luma_max(), 4095);
	EXPECT_EQ(luma_row(v, 0), (std::vector<std::uint16_t>{1, 2048, 4095, 4095, 4095}));
}

TEST(ImageView, Bayer8IsRoundedMeanOfEach2x2Cell)
{
	/*
	 * 4×4 sensor pixels (stride 6) → 2×2 luma. Each luma value is the
	 * 2×2 sum plus 2, shifted right by 2 (the mean, rounded half up):
	 *   [10 20 / 30 41]     sum 101 → 25.25  → 25
	 *   [ 0  1 /  1  1]     sum   3 →  0.75  →  1
	 *   [255 255 / 255 254] sum 1019 → 254.75 → 255
	 *   [100 100 / 100 102] sum 402 → 100.5  → 101
	 */
	std::vector<std::uint8_t> buf = {
		10, 20, 0, 1, kPad, kPad,
		30, 41, 1, 1, kPad, kPad,
		255, 255, 100, 100, kPad, kPad,
		255, 254, 100, 102, kPad, kPad,
	};
	const ImageView v = ImageView::packed(PixelFormat::Bayer8, buf.data(), 4, 4, 6);
	ASSERT_TRUE(v.valid());
	EXPECT_EQ(v.luma_width(), 2);
	EXPECT_EQ(v.luma_height(), 2);
	EXPECT_EQ(v.luma_max(), 255);
	EXPECT_EQ(luma_row(v, 0), (std::vector<std::uint16_t>{25, 1}));
	EXPECT_EQ(luma_row(v, 1), (std::vector<std::uint16_t>{255, 101}));
}

TEST(ImageView, Bayer8OddSizeDropsIncompleteCells)
{
	/* 5×3 sensor pixels hold 2×1 whole cells. */
	std::vector<std::uint8_t> buf(5 * 3, 8);
	const ImageView v = ImageView::packed(PixelFormat::Bayer8, buf.data(), 5, 3, 5);
	ASSERT_TRUE(v.valid());
	EXPECT_EQ(v.luma_width(), 2);
	EXPECT_EQ(v.luma_height(), 1);
	EXPECT_EQ(luma_row(v, 0), (std::vector<std::uint16_t>{8, 8}));
}

namespace {

struct PackedCase {
	PixelFormat format;
	int bytes_per_pixel;
	int r, g, b; /* byte offsets of the channels */
	int x;       /* offset of the unused byte, −1 when none */
};

/*
 * Expected luma of the four test pixels, (77 R + 150 G + 29 B + 128) >> 8:
 *   (255,0,0):   19635 + 128 = 19763 → 77   (truncating would give 76)
 *   (0,255,0):   38250 + 128 = 38378 → 149
 *   (0,0,255):    7395 + 128 =  7523 → 29
 *   (10,200,50): 770 + 30000 + 1450 + 128 = 32348 → 126 (truncating: 125)
 *   (255,255,255): 65280 + 128 = 65408 → 255
 */
const std::uint8_t kPixels[5][3] = {
	{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {10, 200, 50}, {255, 255, 255},
};
const std::vector<std::uint16_t> kLuma = {77, 149, 29, 126, 255};

} /* namespace */

class PackedLuma : public ::testing::TestWithParam<PackedCase>
{
};

TEST_P(PackedLuma, Bt601FixedPointOnKnownPixels)
{
	const PackedCase c = GetParam();
	const int width = 5;
	const int stride = width * c.bytes_per_pixel + 3; /* 3 padding bytes */
	std::vector<std::uint8_t> buf(static_cast<std::size_t>(stride) * 2, kPad);
	for (int y = 0; y < 2; y++) {
		for (int i = 0; i < width; i++) {
			/* Row 1 holds the pixels in reverse order. */
			const std::uint8_t *px = kPixels[y == 0 ? i : width - 1 - i];
			std::uint8_t *p = &buf[static_cast<std::size_t>(y * stride + i * c.bytes_per_pixel)];
			p[c.r] = px[0];
			p[c.g] = px[1];
			p[c.b] = px[2];
			if (c.x >= 0)
				p[c.x] = 0xFF; /* an unused byte read as a channel would change luma */
		}
	}
	const ImageView v = ImageView::packed(c.format, buf.data(), width, 2, stride);
	ASSERT_TRUE(v.valid());
	EXPECT_EQ(v.luma_max(), 255);
	EXPECT_EQ(v.luma_width(), width);
	EXPECT_EQ(luma_row(v, 0), kLuma);
	const std::vector<std::uint16_t> reversed(kLuma.rbegin(), kLuma.rend());
	EXPECT_EQ(luma_row(v, 1), reversed);
}

INSTANTIATE_TEST_SUITE_P(AllPackedFormats, PackedLuma,
			 ::testing::Values(PackedCase{PixelFormat::Rgb24, 3, 0, 1, 2, -1},
					   PackedCase{PixelFormat::Bgr24, 3, 2, 1, 0, -1},
					   PackedCase{PixelFormat::Rgbx32, 4, 0, 1, 2, 3},
					   PackedCase{PixelFormat::Bgrx32, 4, 2, 1, 0, 3},
					   PackedCase{PixelFormat::Xrgb32, 4, 1, 2, 3, 0},
					   PackedCase{PixelFormat::Xbgr32, 4, 3, 2, 1, 0}));

TEST(ImageView, ValidRejectsBadMemorySizeAndStride)
{
	std::vector<std::uint8_t> buf(64 * 4, 0);
	const std::uint8_t *d = buf.data();

	EXPECT_FALSE(ImageView{}.valid()); /* no memory */
	EXPECT_FALSE(ImageView::gray8(nullptr, 4, 4, 4).valid());
	EXPECT_FALSE(ImageView::gray8(d, 0, 4, 4).valid());
	EXPECT_FALSE(ImageView::gray8(d, 4, 0, 4).valid());
	EXPECT_FALSE(ImageView::gray8(d, -4, 4, 4).valid());
	EXPECT_FALSE(ImageView::gray8(d, 4, -1, 4).valid());

	/* The stride must hold a whole row: width × bytes per pixel. */
	EXPECT_TRUE(ImageView::gray8(d, 4, 4, 4).valid());
	EXPECT_FALSE(ImageView::gray8(d, 4, 4, 3).valid());
	EXPECT_FALSE(ImageView::gray8(d, 4, 4, -4).valid());
	EXPECT_TRUE(ImageView::gray16(d, 4, 4, 8, 16).valid());
	EXPECT_FALSE(ImageView::gray16(d, 4, 4, 7, 16).valid());
	EXPECT_TRUE(ImageView::packed(PixelFormat::Rgb24, d, 4, 4, 12).valid());
	EXPECT_FALSE(ImageView::packed(PixelFormat::Bgr24, d, 4, 4, 11).valid());
	EXPECT_TRUE(ImageView::packed(PixelFormat::Xrgb32, d, 4, 4, 16).valid());
	EXPECT_FALSE(ImageView::packed(PixelFormat::Xbgr32, d, 4, 4, 15).valid());
	EXPECT_FALSE(ImageView::packed(PixelFormat::Rgbx32, d, 4, 4, 12).valid());

	/* Bayer needs at least one whole 2×2 cell. */
	EXPECT_TRUE(ImageView::packed(PixelFormat::Bayer8, d, 2, 2, 2).valid());
	EXPECT_FALSE(ImageView::packed(PixelFormat::Bayer8, d, 1, 2, 2).valid());
	EXPECT_FALSE(ImageView::packed(PixelFormat::Bayer8, d, 2, 1, 2).valid());
}

TEST(ImageView, ValidRejectsBadBitDepth)
{
	std::vector<std::uint8_t> buf(32, 0);
	const std::uint8_t *d = buf.data();

	EXPECT_FALSE(ImageView::gray16(d, 2, 2, 4, 0).valid());
	EXPECT_FALSE(ImageView::gray16(d, 2, 2, 4, -1).valid());
	EXPECT_FALSE(ImageView::gray16(d, 2, 2, 4, 17).valid());
	EXPECT_TRUE(ImageView::gray16(d, 2, 2, 4, 1).valid());
	EXPECT_TRUE(ImageView::gray16(d, 2, 2, 4, 10).valid());
	EXPECT_TRUE(ImageView::gray16(d, 2, 2, 4, 12).valid());
	EXPECT_TRUE(ImageView::gray16(d, 2, 2, 4, 16).valid());

	/* 8-bit layouts carry exactly 8 bits. */
	ImageView g8 = ImageView::gray8(d, 2, 2, 2);
	g8.bit_depth = 10;
	EXPECT_FALSE(g8.valid());
	ImageView rgb = ImageView::packed(PixelFormat::Rgb24, d, 2, 2, 6);
	rgb.bit_depth = 16;
	EXPECT_FALSE(rgb.valid());
	ImageView bayer = ImageView::packed(PixelFormat::Bayer8, d, 2, 2, 2);
	bayer.bit_depth = 12;
	EXPECT_FALSE(bayer.valid());
}

TEST(ImageViewCrop, OffsetsClipsAndKeepsBayerCells)
{
	std::vector<std::uint8_t> px(20 * 10);
	for (std::size_t i = 0; i < px.size(); i++)
		px[i] = static_cast<std::uint8_t>(i);
	const ImageView v = ImageView::gray8(px.data(), 20, 10, 20);
	const ImageView c = v.crop(3, 2, 5, 4);
	ASSERT_TRUE(c.valid());
	EXPECT_EQ(c.width, 5);
	EXPECT_EQ(c.height, 4);
	EXPECT_EQ(c.stride_bytes, 20);
	EXPECT_EQ(c.row(0)[0], 2 * 20 + 3);
	EXPECT_EQ(c.row(3)[4], 5 * 20 + 7);
	/* Clipped to the view. */
	const ImageView edge = v.crop(-4, 8, 10, 10);
	EXPECT_EQ(edge.width, 6);
	EXPECT_EQ(edge.height, 2);
	EXPECT_EQ(edge.row(0)[0], 8 * 20);
	EXPECT_FALSE(v.crop(25, 0, 5, 5).valid());
	EXPECT_FALSE(v.crop(2, 2, 0, 5).valid());
	/* x + w past INT_MAX (found by fuzz_metrics on its seed corpus/metrics/bayer8-ramp). */
	const int big = std::numeric_limits<int>::max();
	EXPECT_EQ(v.crop(3, 2, big, big).width, v.width - 3);
	EXPECT_EQ(v.crop(-big, -big, big, big).height, 0);
	EXPECT_EQ(v.crop(big - 1, 0, big, 5).width, 0);

	std::vector<std::uint8_t> rgb(8 * 4 * 3);
	const ImageView p = ImageView::packed(PixelFormat::Rgb24, rgb.data(), 8, 4, 24);
	EXPECT_EQ(p.crop(2, 1, 3, 2).data, rgb.data() + 24 + 6);
	const ImageView b = ImageView::packed(PixelFormat::Bayer8, rgb.data(), 8, 4, 8);
	const ImageView bc = b.crop(3, 1, 2, 2); /* widened to cells: x 2..6, y 0..4 */
	EXPECT_EQ(bc.width, 4);
	EXPECT_EQ(bc.height, 4);
	EXPECT_EQ(bc.data, rgb.data() + 2);
}
