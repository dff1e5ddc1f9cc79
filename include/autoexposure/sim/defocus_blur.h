/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <opencv2/core/mat.hpp>

namespace autoexposure::sim {

/*
 * The simulated lens, a thin lens. The focus position f (0..1, hdrsimsrc's
 * focus property, ExposureSettings::focus) focuses at the distance z_f with
 * 1/z_f = f · kNearFocusDioptres: 0 at infinity, 0.5 at 2 m, 1 at 1 m. A
 * point at depth z is blurred with σ ∝ aperture · |1/z − 1/z_f| (the circle
 * of confusion), kBlurWidthPerDioptre of the frame width per dioptre.
 */

/** Dioptres (1/m) the lens focuses at for focus 1 (1 m). */
constexpr double kNearFocusDioptres = 1.0;
/** The focus range's end, 0.77 m: 0..kFocusMax holds paper 000's 14 focus
 * levels 0.1 D apart, kInFocusPosition among them. */
constexpr double kFocusMax = 1.3;
/** The focus position at which a scene without depth is sharp. */
constexpr double kInFocusPosition = 0.5;
/** The depth of scenes without depth information: where focus 0.5 focuses (2 m). */
constexpr double kDefaultDepthM = 1.0 / (kInFocusPosition * kNearFocusDioptres);
/**
 * Blur σ per dioptre of defocus, as a fraction of the frame width (the
 * aperture): 2 % of the width at focus 0 or 1 for a scene at 2 m.
 */
constexpr double kBlurWidthPerDioptre = 0.04;
/** Focal length in frame heights (a vertical field of view of ≈ 45°). */
constexpr double kFocalLengthFrameHeights = 1.2;

/** 1/z_f in dioptres for @p focus. */
double focused_dioptres(double focus);
/** The focus at which depth @p depth_m is sharp (above 1 nearer than 1 m). */
double focus_for_depth(double depth_m);

/**
 * Blur σ in pixels of a point at @p dioptres (1/z) with the lens at
 * @p focus, on a frame @p width_px wide: kBlurWidthPerDioptre · width ·
 * |dioptres − focused_dioptres(focus)|, quantised to ⅛ px so that jitter
 * does not defeat caching.
 */
double defocus_sigma_px(double dioptres, double focus, int width_px);

/** σ for a scene without depth (at kDefaultDepthM): linear in |focus − 0.5|. */
double defocus_sigma_px(double focus, int width_px);

/**
 * Gaussian blur of σ = @p sigma_px (reflecting borders). Large σ use three
 * box passes, whose cost does not grow with σ, at most twice the image
 * wide (where the image is flat). NaN is no blur.
 */
void defocus_blur(const cv::Mat &src, cv::Mat *dst, double sigma_px);

/**
 * The nearest depth rendered, in dioptres (1 mm): nearer points, even
 * 1e-300 m, blur as much as 1 mm does, never less.
 */
constexpr double kMaxDioptres = 1e3;

/** Below this σ the blur is invisible and skipped. */
constexpr double kSharpSigmaPx = 0.25;

} /* namespace autoexposure::sim */
