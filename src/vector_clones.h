/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * Hot loops are plain loops the compiler vectorises. On x86-64 each carries
 * a clone for AVX2 + FMA machines (x86-64-v3), picked at run time, so the
 * baseline build still runs everywhere. The metric sources are also built
 * with -ffp-contract=fast and -fvect-cost-model=dynamic (src/meson.build):
 * FMA contraction is off under -std=c++17, and -O2 builds, as distributions
 * make them, would otherwise leave the float loops scalar.
 */
#pragma once

#if defined(__x86_64__) && defined(__clang__)
#define AE_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#elif defined(__x86_64__) && defined(__GNUC__)
#define AE_VECTOR_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define AE_VECTOR_CLONES
#endif
