/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

namespace autoexposure {

/**
 * Process-wide switch to the scalar reference forms of the gradient
 * methods' per-pixel loops (the code before they were vectorised and
 * fused) and of the packed RGB and Bayer luma rows of meter() and
 * make_working_image(): the unit tests pin the fast forms against them, and ae-perf
 * times both side by side. Off by default; not meant to change while a
 * frame is processed.
 */
void set_reference_kernels(bool on);
bool reference_kernels();

} /* namespace autoexposure */
