/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * Shared by the fuzz targets: a reader that turns the fuzzer's bytes into
 * sizes, choices and numbers (never failing: past the end everything reads
 * as 0), and FUZZ_CHECK for the properties a target asserts beyond "no
 * crash". Plain C++ so the same targets build with gcc for the corpus
 * replay (replay_main.cpp); clang's FuzzedDataProvider is not on gcc's path.
 */
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

/* What every target defines (and the replay driver calls). */
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size);
extern "C" int LLVMFuzzerInitialize(int *argc, char ***argv);

/* A broken property is a crash: libFuzzer saves the input, the replay fails. */
#define FUZZ_CHECK(cond)                                                                  \
	do {                                                                              \
		if (!(cond)) {                                                            \
			std::fprintf(stderr, "%s:%d: FUZZ_CHECK failed: %s\n", __FILE__,  \
				     __LINE__, #cond);                                    \
			std::abort();                                                     \
		}                                                                         \
	} while (0)

class FuzzInput
{
public:
	FuzzInput(const std::uint8_t *data, std::size_t size) : data_(data), size_(size) {}

	std::size_t remaining() const { return size_ - pos_; }

	/* Little-endian, zero-filled past the end. */
	template<typename T>
	T take()
	{
		std::uint64_t v = 0;
		for (std::size_t i = 0; i < sizeof(T); i++)
			v |= static_cast<std::uint64_t>(byte()) << (8 * i);
		return static_cast<T>(v);
	}

	/* lo..hi inclusive. */
	std::uint32_t range(std::uint32_t lo, std::uint32_t hi)
	{
		const std::uint64_t span = static_cast<std::uint64_t>(hi) - lo + 1;
		const std::uint32_t raw = span <= 256 ? take<std::uint8_t>()
				       : span <= 65536 ? take<std::uint16_t>()
						       : take<std::uint32_t>();
		return lo + static_cast<std::uint32_t>(raw % span);
	}

	bool boolean() { return take<std::uint8_t>() & 1; }

	/*
	 * A double that is often one of the values parsers trip on (NaN,
	 * infinities, extremes, denormals, signed zero), else a small integer,
	 * a float or any bit pattern.
	 */
	double number()
	{
		static const double special[] = {
			std::numeric_limits<double>::quiet_NaN(),
			std::numeric_limits<double>::infinity(),
			-std::numeric_limits<double>::infinity(),
			std::numeric_limits<double>::max(),
			-std::numeric_limits<double>::max(),
			std::numeric_limits<double>::denorm_min(),
			std::numeric_limits<double>::min(),
			0.0, -0.0, 1.0, -1.0, 0.5, 1e300, -1e300, 1e-300, 4294967296.0,
		};
		const std::uint8_t tag = take<std::uint8_t>();
		switch (tag & 3) {
		case 0:
			return special[(tag >> 2) % (sizeof(special) / sizeof(special[0]))];
		case 1:
			return static_cast<double>(take<std::int16_t>());
		case 2: {
			const std::uint32_t bits = take<std::uint32_t>();
			float f;
			std::memcpy(&f, &bits, sizeof(f));
			return f;
		}
		default: {
			const std::uint64_t bits = take<std::uint64_t>();
			double d;
			std::memcpy(&d, &bits, sizeof(d));
			return d;
		}
		}
	}

	float raw_float()
	{
		const std::uint32_t bits = take<std::uint32_t>();
		float f;
		std::memcpy(&f, &bits, sizeof(f));
		return f;
	}

	/* The bytes not read yet; the reader is then at the end. */
	std::string rest()
	{
		std::string s(reinterpret_cast<const char *>(data_ + pos_), size_ - pos_);
		pos_ = size_;
		return s;
	}

private:
	std::uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }

	const std::uint8_t *data_;
	std::size_t size_;
	std::size_t pos_ = 0;
};
