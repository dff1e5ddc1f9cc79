/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>

#include "autoexposure/image_view.h"

namespace autoexposure {

/**
 * Luma row @p y of an 8-bit packed RGB or Bayer view into
 * out[0 .. luma_width()): the values ImageView::luma_row() gives (its scalar
 * loop is the reference the tests pin this against, to the bit), in bytes
 * and vectorised. False, and nothing written, for the gray formats.
 */
bool luma_row8(const ImageView &view, int y, std::uint8_t *out);

} /* namespace autoexposure */
