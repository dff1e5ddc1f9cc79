/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/metrics/reference_kernels.h"

#include <atomic>

namespace autoexposure {

namespace {
std::atomic<bool> g_reference{false};
}

void set_reference_kernels(bool on)
{
	g_reference.store(on, std::memory_order_relaxed);
}

bool reference_kernels()
{
	return g_reference.load(std::memory_order_relaxed);
}

} /* namespace autoexposure */
