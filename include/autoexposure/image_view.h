/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstddef>
#include <cstdint>

namespace autoexposure {

/** Pixel layouts the core can read luma from. */
enum class PixelFormat {
	Gray8,   /**< one byte per pixel; also the Y plane of I420/NV12 */
	Gray16,  /**< little-endian 16-bit words holding bit_depth significant bits */
	Rgb24,
	Bgr24,
	Rgbx32,
	Bgrx32,
	Xrgb32,
	Xbgr32,
	Bayer8,  /**< any 2×2 Bayer order: luma is the mean of each 2×2 cell */
};

/**
 * A read-only view over image memory owned by someone else (a mapped
 * GstBuffer, a cv::Mat). Nothing is copied; the memory must outlive the view.
 */
struct ImageView {
	const std::uint8_t *data = nullptr;
	int width = 0;  /**< pixels of the buffer (Bayer: sensor pixels) */
	int height = 0;
	std::ptrdiff_t stride_bytes = 0;
	PixelFormat format = PixelFormat::Gray8;
	int bit_depth = 8; /**< significant bits of a sample (Gray16: 1..16) */

	static ImageView gray8(const void *data, int width, int height,
			       std::ptrdiff_t stride_bytes);
	static ImageView gray16(const void *data, int width, int height,
				std::ptrdiff_t stride_bytes, int bit_depth);
	static ImageView packed(PixelFormat format, const void *data, int width,
				int height, std::ptrdiff_t stride_bytes);

	/** True when the memory, size, stride and bit depth make sense together. */
	bool valid() const;

	/** Size of the luma image (Bayer: half the sensor in each direction). */
	int luma_width() const;
	int luma_height() const;
	/** Largest luma value: 2^bit_depth − 1 for gray, 255 otherwise. */
	int luma_max() const;

	/** Luma row @p y (luma coordinates) into out[0 .. luma_width()), values 0..luma_max(). */
	void luma_row(int y, std::uint16_t *out) const;

	const std::uint8_t *row(int y) const { return data + y * stride_bytes; }

	/**
	 * The part of the view from pixel (@p x, @p y), @p w × @p h, clipped to
	 * the view (Bayer: widened to whole 2×2 cells). An empty view when
	 * nothing is left.
	 */
	ImageView crop(int x, int y, int w, int h) const;
};

} /* namespace autoexposure */
