/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include "autoexposure/image_view.h"

namespace autoexposure {

inline int bytes_per_pixel(PixelFormat f)
{
	switch (f) {
	case PixelFormat::Gray8:
	case PixelFormat::Bayer8:
		return 1;
	case PixelFormat::Gray16:
		return 2;
	case PixelFormat::Rgb24:
	case PixelFormat::Bgr24:
		return 3;
	case PixelFormat::Rgbx32:
	case PixelFormat::Bgrx32:
	case PixelFormat::Xrgb32:
	case PixelFormat::Xbgr32:
		return 4;
	}
	return 1;
}

/* Offsets of R, G and B within a packed pixel. */
inline void rgb_offsets(PixelFormat f, int *r, int *g, int *b)
{
	switch (f) {
	case PixelFormat::Rgb24:
	case PixelFormat::Rgbx32:
		*r = 0, *g = 1, *b = 2;
		break;
	case PixelFormat::Bgr24:
	case PixelFormat::Bgrx32:
		*r = 2, *g = 1, *b = 0;
		break;
	case PixelFormat::Xrgb32:
		*r = 1, *g = 2, *b = 3;
		break;
	case PixelFormat::Xbgr32:
		*r = 3, *g = 2, *b = 1;
		break;
	default:
		*r = *g = *b = 0;
		break;
	}
}

} /* namespace autoexposure */
