/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * AVX2 intrinsics for the loops GCC 12 does not vectorise (a clamp, a float
 * to int conversion and a look-up together): the kernels are compiled for
 * AVX2 alone and chosen at run time, a scalar loop doing the rest of a row
 * and the whole of it elsewhere.
 */
#pragma once

#if defined(__x86_64__) && defined(__GNUC__)
#define AE_AVX2_KERNELS 1
#include <immintrin.h>
#define AE_AVX2 __attribute__((target("avx2")))

namespace autoexposure {

inline bool cpu_has_avx2()
{
	static const bool yes = __builtin_cpu_supports("avx2");
	return yes;
}

} /* namespace autoexposure */
#endif
