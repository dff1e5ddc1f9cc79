/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <vector>

#include <opencv2/core/mat.hpp>

namespace autoexposure {

/**
 * Zhang 2017's soft-percentile weights over S values sorted ascending
 * (thesis eq. 3.10): W(i) = sin(π i / (2 p S))^k for i ≤ pS, else
 * sin(π/2 − π (i − pS) / (2 (S − pS)))^k, normalised to sum 1. Index i
 * runs 1..S. Returned in rank order. p is clamped to [0, 1]; p S < 1 leaves
 * only the falling branch, p = 1 only the rising one (no division by zero).
 */
std::vector<double> soft_percentile_weights(int count, double p, double k);

/**
 * Σ W(rank(i)) · G(i) over @p values (any order) with the weights above,
 * ranking by a histogram of @p bins bins over [0, max] instead of a full
 * sort: values in one bin share the mean weight of the ranks they occupy.
 * @p bins = 0 sorts exactly (the reference). Values are gradient
 * magnitudes, finite and ≥ 0; 0 for no values.
 */
double soft_percentile(const std::vector<float> &values, double p, double k, int bins = 4096);

/**
 * The weight soft_percentile() gives each of @p values, in their order (for
 * Zhang's derivative Σ W(i) ∂G(i)/∂Δt): Σ weights · values is
 * soft_percentile() with the same @p bins. Values that tie share their ranks'
 * mean weight (with @p bins = 0 they are ranked in sort order).
 */
void soft_percentile_value_weights(const std::vector<float> &values, double p, double k,
				   int bins, std::vector<float> *weights);

} /* namespace autoexposure */
