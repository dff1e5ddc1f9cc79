/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>

namespace autoexposure::sim {

/**
 * Deterministic N(0,1) samples for one frame: sample i is a function of
 * (seed, frame, i) only, so the same seed and frame give the same pixels in
 * any order and on any thread. A counter-based hash picks an entry of a
 * precomputed, stratified normal table — far cheaper than a per-pixel
 * std::normal_distribution and identical on every standard library.
 */
class GaussianNoise
{
public:
	static constexpr int kTableBits = 14;

	GaussianNoise(std::uint32_t seed, std::uint64_t frame);

	float operator()(std::uint64_t index) const
	{
		return table_[mix(key_ + index) >> (64 - kTableBits)];
	}

	/** splitmix64's finaliser: every input bit reaches every output bit. */
	static std::uint64_t mix(std::uint64_t x)
	{
		x ^= x >> 30;
		x *= 0xbf58476d1ce4e5b9ull;
		x ^= x >> 27;
		x *= 0x94d049bb133111ebull;
		x ^= x >> 31;
		return x;
	}

private:
	std::uint64_t key_;
	const float *table_;
};

} /* namespace autoexposure::sim */
