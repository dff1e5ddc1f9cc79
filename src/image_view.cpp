/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/image_view.h"
#include "pixel_layout.h"

#include <algorithm>
#include <cstring>

namespace autoexposure {

ImageView ImageView::gray8(const void *data, int width, int height, std::ptrdiff_t stride_bytes)
{
	ImageView v;
	v.data = static_cast<const std::uint8_t *>(data);
	v.width = width;
	v.height = height;
	v.stride_bytes = stride_bytes;
	v.format = PixelFormat::Gray8;
	v.bit_depth = 8;
	return v;
}

ImageView ImageView::gray16(const void *data, int width, int height,
			    std::ptrdiff_t stride_bytes, int bit_depth)
{
	ImageView v = gray8(data, width, height, stride_bytes);
	v.format = PixelFormat::Gray16;
	v.bit_depth = bit_depth;
	return v;
}

ImageView ImageView::packed(PixelFormat format, const void *data, int width, int height,
			    std::ptrdiff_t stride_bytes)
{
	ImageView v = gray8(data, width, height, stride_bytes);
	v.format = format;
	return v;
}

bool ImageView::valid() const
{
	if (!data || width <= 0 || height <= 0)
		return false;
	if (stride_bytes < static_cast<std::ptrdiff_t>(width) * bytes_per_pixel(format))
		return false;
	if (format == PixelFormat::Gray16)
		return bit_depth >= 1 && bit_depth <= 16;
	if (format == PixelFormat::Bayer8)
		return width >= 2 && height >= 2 && bit_depth == 8;
	return bit_depth == 8;
}

ImageView ImageView::crop(int x, int y, int w, int h) const
{
	/* 64-bit, so x + w cannot overflow for any ints. */
	std::int64_t x0 = x, y0 = y, x1 = x0 + w, y1 = y0 + h;
	if (format == PixelFormat::Bayer8) {
		x0 &= ~std::int64_t{1};
		y0 &= ~std::int64_t{1};
		x1 = (x1 + 1) & ~std::int64_t{1};
		y1 = (y1 + 1) & ~std::int64_t{1};
	}
	x0 = x0 < 0 ? 0 : x0;
	y0 = y0 < 0 ? 0 : y0;
	x1 = x1 > width ? width : x1;
	y1 = y1 > height ? height : y1;
	if (!data || x1 <= x0 || y1 <= y0)
		return ImageView();
	ImageView v = *this;
	v.data = data + y0 * stride_bytes + static_cast<std::ptrdiff_t>(x0) * bytes_per_pixel(format);
	v.width = static_cast<int>(x1 - x0);
	v.height = static_cast<int>(y1 - y0);
	return v;
}

int ImageView::luma_width() const
{
	return format == PixelFormat::Bayer8 ? width / 2 : width;
}

int ImageView::luma_height() const
{
	return format == PixelFormat::Bayer8 ? height / 2 : height;
}

int ImageView::luma_max() const
{
	return format == PixelFormat::Gray16 ? (1 << bit_depth) - 1 : 255;
}

void ImageView::luma_row(int y, std::uint16_t *out) const
{
	const int w = luma_width();
	switch (format) {
	case PixelFormat::Gray8: {
		const std::uint8_t *p = row(y);
		for (int x = 0; x < w; x++)
			out[x] = p[x];
		return;
	}
	case PixelFormat::Gray16: {
		/* Samples above the bit depth are clipped, never wrapped. */
		const std::uint8_t *p = row(y);
		const std::uint16_t max = static_cast<std::uint16_t>(luma_max());
		for (int x = 0; x < w; x++) {
			std::uint16_t s;
			std::memcpy(&s, p + 2 * x, 2);
			out[x] = std::min(s, max);
		}
		return;
	}
	case PixelFormat::Bayer8: {
		const std::uint8_t *p0 = row(2 * y);
		const std::uint8_t *p1 = row(2 * y + 1);
		for (int x = 0; x < w; x++)
			out[x] = static_cast<std::uint16_t>(
				(p0[2 * x] + p0[2 * x + 1] + p1[2 * x] + p1[2 * x + 1] + 2) >> 2);
		return;
	}
	default: {
		/* BT.601 luma in 8-bit fixed point (77 + 150 + 29 = 256). */
		int r, g, b;
		rgb_offsets(format, &r, &g, &b);
		const int bpp = bytes_per_pixel(format);
		const std::uint8_t *p = row(y);
		for (int x = 0; x < w; x++, p += bpp)
			out[x] = static_cast<std::uint16_t>((77 * p[r] + 150 * p[g] + 29 * p[b] + 128) >> 8);
		return;
	}
	}
}

} /* namespace autoexposure */
