/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "autoexposure/camera_response.h"
#include "autoexposure/exposure_settings.h"
#include "autoexposure/sim/scene_source.h"

namespace autoexposure::sim {

/** One real capture of an exposure stack. */
struct StackImage {
	std::string file;        /**< as listed in exposures.txt */
	int line = 0;            /**< its line there, for messages */
	double exposure_us = 0.0;
	double gain_db = 0.0;
	cv::Mat pixels;          /**< CV_8U or CV_16U, 1 or 3 channels (Bayer demosaiced to BGR) */
	double max_code = 255.0; /**< the code of full scale: 255, 65535 or 2^bits − 1 */

	ExposureSettings settings() const;
	/** exposure_us · 10^(gain_db/20): what stacks are ordered and searched by. */
	double exposure_value_us() const;
};

/**
 * Images of one static scene at several exposures: a folder of images and
 * an exposures.txt (docs/elements.md, "Exposure stacks"):
 *
 *     # comment; blank lines are skipped
 *     bits 12              optional: 16-bit files hold 12-bit codes
 *     bayer RGGB           optional: 1-channel files are raw mosaics (RGGB, BGGR, GRBG, GBRG)
 *     FILE SECONDS [GAIN_DB]
 *
 * File names hold no blanks. Every image has the same size and its own
 * exposure value (time × gain).
 */
struct ExposureStack {
	static constexpr const char *kListName = "exposures.txt";

	std::string dir;
	std::vector<StackImage> images; /**< by ascending exposure value */

	/** False and *error (naming the file, the line) when DIR is no usable stack. */
	static bool load(const std::string &dir, ExposureStack *out, std::string *error);
	/** As load(), from @p list (the text of an exposures.txt) and the images in @p dir. */
	static bool parse(const std::string &dir, const std::string &list, ExposureStack *out,
			  std::string *error);

	/**
	 * The image closest to @p settings in ln(exposure × gain); of two equally
	 * close, the darker one.
	 */
	const StackImage &nearest(const ExposureSettings &settings) const;

	/** Every image as luma in [0,1] (BGR through Rec. 601 luma), for calibrate_response(). */
	std::vector<SweepImage> sweep() const;
};

/** The sub-folders of @p dir named by digits only, as stacks in numeric order. */
bool load_stack_sequence(const std::string &dir, std::vector<ExposureStack> *out,
			 std::string *error);

/**
 * The inverse response recovered from the stack: calibrate_response() with
 * its defaults over sweep() (at least 3 images, spanning 2 stops, …).
 */
bool recover_response(const ExposureStack &stack, CameraResponse *out, std::string *error);

/**
 * Debevec & Malik's weighted merge (SIGGRAPH 1997, eq. 6), per channel:
 *   ln E = Σ_k w(I_k) (g(I_k) − ln t_k) / Σ_k w(I_k)
 * with t_k the exposure value in µs, but with w(I) = f⁻¹(I)/f⁻¹(clip_high) ·
 * (1 − I) — ∝ the signal, which is ln E's inverse variance under shot noise,
 * tapered to 0 at full scale — rather than their hat min(I, 1 − I), which on
 * a gamma or sRGB camera trusts the noisy dark codes as much as mid-grey.
 * Codes outside [clip_low, clip_high] weigh 0. A sample no image exposes
 * usefully takes the shortest image's value where it is bright, the
 * longest's where it is dark.
 *
 * Units: E · full_well_e / radiance_scale of the default SensorParameters,
 * so that the simulator renders a stack of a linear camera at its own
 * exposures (g is anchored g(0.5) = ln 0.5 by calibrate_response). Only the
 * ratios between pixels are measured: the scale is as good as g's anchor.
 * Returns CV_32FC3 (grey stacks are replicated to three channels).
 */
struct MergeOptions {
	double clip_low = 0.02;
	double clip_high = 0.98;
};

bool merge_stack(const ExposureStack &stack, const CameraResponse &response,
		 const MergeOptions &options, cv::Mat *radiance_bgr, std::string *error);

/**
 * "stack:DIR" (one instant) and "stack-seq:DIR" (frame n shows sub-folder n,
 * the last one from then on) as a scene.
 */
class StackScene : public SceneSource
{
public:
	static std::unique_ptr<StackScene> open(const std::string &dir, bool sequence,
						const SceneOptions &options, std::string *error);

	std::string description() const override;
	SceneLayers render(int width, int height) const override;
	std::size_t instant(std::uint64_t frame) const override;
	SceneLayers render_instant(std::size_t instant, int width, int height) const override;
	const StackImage *capture(std::uint64_t frame, const ExposureSettings &settings) const override;
	std::vector<ExposureSettings> captured_settings(std::uint64_t frame) const override;

	StackMode mode() const { return options_.stack_mode; }
	const std::vector<ExposureStack> &stacks() const { return stacks_; }
	/** Merge mode: the radiance of each instant (CV_32FC3), as merge_stack() made it. */
	const std::vector<cv::Mat> &radiance() const { return radiance_; }

private:
	StackScene() = default;

	std::string spec_;
	SceneOptions options_;
	std::vector<ExposureStack> stacks_;
	std::vector<cv::Mat> radiance_;
};

class FrameRenderer;

/**
 * Frame @p frame of @p renderer (its format, sensor, scene) taken at each of
 * @p settings: a stack named image00.png, image01.png, …, for write_stack().
 * Image k has noise seed @p seed + k: a real camera's captures have noise
 * of their own, and with one seed the noise would not average out in a merge.
 */
std::vector<StackImage> render_stack(FrameRenderer &renderer,
				     const std::vector<ExposureSettings> &settings,
				     std::uint64_t frame, std::uint32_t seed);

/**
 * Writes @p images as PNGs (their pixels as they are: 8 or 16 bits) named
 * by their file field, and the exposures.txt listing them, into the
 * existing folder @p dir; @p header becomes a comment line.
 */
bool write_stack(const std::string &dir, const std::vector<StackImage> &images,
		 const std::string &header, std::string *error);

} /* namespace autoexposure::sim */
