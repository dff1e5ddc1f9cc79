/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <vector>

#include <opencv2/core/mat.hpp>

namespace autoexposure {

/**
 * Shim 2014's mapping of gradient magnitude to information (paper 002 eq.
 * 1–2). Both values assume the magnitude normalisation of
 * gradient_information(): the 3×3 Sobel magnitude of a [0,1] image divided
 * by 4√2, so a full-range step edge has m = 1/√2 ≈ 0.71 and no pixel
 * exceeds 2√5/(4√2) ≈ 0.79. Under another scaling (the thesis' δ 0.8, an
 * 8-bit Sobel) the same δ means something else.
 */
struct GradientInformationParams {
	double delta = 0.06;    /**< threshold δ on the normalised magnitude (paper 002: 0.11) */
	double lambda = 1000.0; /**< steepness λ of the log mapping */
};

/**
 * Shim's gradient information, normalised per pixel so it does not depend on
 * the resolution: with m_i the 3×3 Sobel magnitude of @p luma01 (CV_32F in
 * [0,1]) divided by 4√2 (|g_x|, |g_y| ≤ 4 bound it),
 * m̄_i = log(λ(m_i − δ) + 1) / log(λ(1 − δ) + 1) for m_i ≥ δ, else 0, and
 * the result is Σ m̄_i / N (0..1). Borders are replicated. 0 for an empty
 * or non-CV_32FC1 image, or parameters without a range (λ ≤ 0, δ ≥ 1).
 */
double gradient_information(const cv::Mat &luma01, const GradientInformationParams &params);

/**
 * gradient_information() of luma01^γ for each γ in @p gammas, in that
 * order (γ < 1 brightens; pixels ≤ 0 count as 0; a γ outside (0, 100]
 * gives 0). Exact per γ to float precision (within 1e-6 of cv::pow +
 * cv::Sobel): log2 of the image is taken once, each γ then costs one exp2,
 * one Sobel, one √ and one log per pixel, all vectorised. 7 γ on 320×200
 * take about 0.55 ms on one 2.1 GHz core.
 */
std::vector<double> gradient_information_gamma(const cv::Mat &luma01,
					       const std::vector<double> &gammas,
					       const GradientInformationParams &params);
/** The same into @p out (resized to gammas.size()): no allocation once it has the size. */
void gradient_information_gamma(const cv::Mat &luma01, const std::vector<double> &gammas,
				const GradientInformationParams &params, std::vector<double> *out);

/**
 * Per-cell sums of m̄ on a cols × rows grid (Shin 2019's gradient term),
 * row-major, each divided by the cell's pixel count (cell c spans columns
 * ⌊c·W/cols⌋ .. ⌊(c+1)·W/cols⌋ − 1, rows likewise; empty cells are 0). The
 * Sobel sees the whole image, not the cell. Empty for cols or rows ≤ 0.
 */
std::vector<double> gradient_information_cells(const cv::Mat &luma01, int cols, int rows,
					       const GradientInformationParams &params);
/** The same into @p out (resized to cols × rows): no allocation once it has the size. */
void gradient_information_cells(const cv::Mat &luma01, int cols, int rows,
				const GradientInformationParams &params, std::vector<double> *out);

} /* namespace autoexposure */
