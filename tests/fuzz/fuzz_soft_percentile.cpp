/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * soft_percentile(), soft_percentile_value_weights() and
 * soft_percentile_weights() on any count of finite, non-negative values
 * (their contract: gradient magnitudes), denormals and FLT_MAX included,
 * any p and k, histogram ranking or the exact sort. The result is a
 * weighted mean, so it lies within the values, and Σ weights · values
 * gives it back.
 */
#include <algorithm>
#include <cmath>
#include <vector>

#include "autoexposure/metrics/soft_percentile.h"
#include "fuzz_input.h"

namespace ae = autoexposure;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
	FuzzInput in(data, size);
	const double p = in.boolean() ? in.number() : in.range(0, 100) / 100.0;
	const double k = in.boolean() ? in.number() : in.range(0, 8);
	const int bins = static_cast<int>(in.range(0, 65537)) - 1;
	const int count = static_cast<int>(in.range(0, 2048)) - 1;

	std::vector<float> values;
	while (in.remaining() >= 4) {
		/* Raw bits or a few distinct levels (ties, as flat image areas give). */
		const float v = in.boolean() ? std::fabs(in.raw_float()) : in.range(0, 3) * 0.25f;
		if (std::isfinite(v))
			values.push_back(v);
	}

	const double result = ae::soft_percentile(values, p, k, bins);
	const float max = values.empty() ? 0.0f : *std::max_element(values.begin(), values.end());
	FUZZ_CHECK(std::isfinite(result));
	FUZZ_CHECK(result >= 0.0 && result <= static_cast<double>(max) * (1.0 + 1e-6));

	std::vector<float> weights;
	ae::soft_percentile_value_weights(values, p, k, bins, &weights);
	FUZZ_CHECK(weights.size() == values.size());
	double sum = 0.0;
	for (std::size_t i = 0; i < values.size(); i++) {
		FUZZ_CHECK(std::isfinite(weights[i]) && weights[i] >= 0.0f);
		sum += static_cast<double>(weights[i]) * values[i];
	}
	/* Weights are floats: agreement to float precision of the largest value. */
	FUZZ_CHECK(std::fabs(sum - result) <= 1e-4 * static_cast<double>(max) + 1e-30);

	const std::vector<double> w = ae::soft_percentile_weights(count, p, k);
	FUZZ_CHECK(w.size() == static_cast<std::size_t>(std::max(count, 0)));
	double total = 0.0;
	for (double x : w) {
		FUZZ_CHECK(std::isfinite(x) && x >= 0.0);
		total += x;
	}
	FUZZ_CHECK(w.empty() || std::fabs(total - 1.0) < 1e-9);
	return 0;
}
