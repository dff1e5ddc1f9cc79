/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "autoexposure/exposure_settings.h"
#include "autoexposure/sim/box_script.h"
#include "autoexposure/sim/illumination_script.h"
#include "autoexposure/sim/motion_path.h"
#include "autoexposure/sim/scene_lines.h"
#include "autoexposure/sim/scene_source.h"
#include "autoexposure/sim/sensor_model.h"
#include "autoexposure/sim/target_script.h"

namespace autoexposure::sim {

enum class OutputFormat {
	Gray8,  /**< luminance, one byte */
	Gray16, /**< luminance, little-endian 16-bit word holding bit_depth bits */
	Bgr24,  /**< three bytes B, G, R, each channel a sensor of its own */
};

struct FrameFormat {
	OutputFormat format = OutputFormat::Gray8;
	int width = 640;
	int height = 480;

	bool operator==(const FrameFormat &o) const
	{
		return format == o.format && width == o.width && height == o.height;
	}
	bool operator!=(const FrameFormat &o) const { return !(*this == o); }
};

/** What one frame is taken with. */
struct FrameRequest {
	std::uint64_t index = 0; /**< frames since start: drives scripts, motion, noise */
	double time_s = 0.0;     /**< shutter opening, stream time (flicker) */
	ExposureSettings settings;
};

/**
 * Renders frames of a scene through the camera model. The scene is resampled
 * to the frame height (and the motion's overscan width) once per format, and
 * defocused once per focus value (the last few are kept), so a frame costs
 * only the illumination sum, the crop, the moving objects, the noise and
 * the quantisation.
 *
 * Defocus follows the scene's depth (SceneSource::depth; a scene without
 * one is at kDefaultDepthM, sharp at focus 0.5) through the thin lens of
 * defocus_blur.h: the view is cut into depth planes 1/32 dioptre apart,
 * each blurred by its own σ and the results summed.
 */
class FrameRenderer
{
public:
	explicit FrameRenderer(std::shared_ptr<const SceneSource> scene);

	void set_format(const FrameFormat &format);
	/** For Gray8 and Bgr24 the bit depth is forced to 8. */
	void set_sensor(const SensorParameters &params);
	void set_illumination(const IlluminationScript &script) { illumination_ = script; }
	void set_motion(const MotionPath &motion);
	void set_seed(std::uint32_t seed) { seed_ = seed; }
	/**
	 * A target drawn over the scene (sharp, lit by the illumination
	 * layer "target"); an inactive script or an empty pattern removes it.
	 */
	void set_target(const TargetScript &script, const TargetPattern &pattern);
	const TargetScript &target() const { return target_; }
	/**
	 * Ground truth: the corners of the target's outline (the pattern's
	 * border_inset in) at @p frame, pixels of the current format; false
	 * when there is no target.
	 */
	bool target_corners(std::uint64_t frame, double out[8]) const;

	/**
	 * A box in front of the scene with its own depth (the paper's
	 * test-focus object), drawn under the target; an inactive script
	 * removes it.
	 */
	void set_box(const BoxScript &script) { box_ = script; }
	const BoxScript &box() const { return box_; }

	/**
	 * Ground truth for line detection: the straight edges visible in frame
	 * @p frame, in pixels of the current format (scene_lines.h), after the
	 * motion's crop, clipped to the frame; the box's eight edges included
	 * and the scene's edges behind it removed. Empty for scenes without
	 * known lines (radiance files, exposure stacks) and no box.
	 */
	LineSegments ground_truth_lines(std::uint64_t frame) const;

	const FrameFormat &format() const { return format_; }
	const SceneSource &scene() const { return *scene_; }
	const SensorModel &sensor() const { return sensor_; }

	/** Bytes of one row without padding. */
	std::size_t row_bytes() const;

	/**
	 * Builds the scene caches for the current format and motion now rather
	 * than in the next render(), so a live stream's first frame is not late.
	 */
	void prepare();

	/**
	 * Renders @p request into @p data (rows @p stride_bytes apart, ≥ row_bytes()).
	 * A scene that replays real captures (SceneSource::capture) gives its
	 * image instead, only resampled and converted to the format: no noise,
	 * illumination, motion, focus or target.
	 */
	void render(const FrameRequest &request, std::uint8_t *data,
		    std::ptrdiff_t stride_bytes);

private:
	struct CachedLayer {
		std::string name;
		cv::Mat base; /**< resampled radiance, CV_32F (gray) or CV_32FC3 */
	};
	/** The pixels of the view within one depth bin. */
	struct DepthPlane {
		double dioptres = 0.0; /**< their mean 1/z */
		cv::Rect roi;          /**< their bounding box */
		cv::Mat mask;          /**< CV_8UC1 over roi, 255 inside */
	};
	/** The layers defocused for one focus: one σ per plane. */
	struct FocusEntry {
		std::vector<double> sigmas_px;
		std::vector<cv::Mat> layers;
	};

	int scene_width() const;
	void prepare_layers();
	void prepare_planes();
	const FocusEntry &layers_at_focus(double focus);
	void defocus_layer(const cv::Mat &base, const std::vector<double> &sigmas_px,
			   cv::Mat *out) const;
	void draw_box(const FrameRequest &request);
	void render_rows(int y_begin, int y_end, const FrameRequest &request,
			 const std::vector<const cv::Mat *> &layers,
			 const std::vector<float> &factors, int crop_x,
			 std::uint8_t *data, std::ptrdiff_t stride_bytes) const;
	void draw_target(const FrameRequest &request);
	void copy_capture(const StackImage &image, std::uint8_t *data, std::ptrdiff_t stride_bytes);

	std::shared_ptr<const SceneSource> scene_;
	FrameFormat format_;
	SensorParameters sensor_params_;
	SensorModel sensor_;
	IlluminationScript illumination_;
	MotionPath motion_;
	std::uint32_t seed_ = 0;

	std::vector<CachedLayer> layers_; /**< empty until prepared for format_ */
	std::vector<DepthPlane> planes_;  /**< prepared with layers_ */
	std::vector<FocusEntry> focus_cache_; /**< most recently used first */
	std::size_t focus_cache_capacity_ = 1;
	std::size_t instant_ = 0;         /**< the scene instant layers_ show */
	/** Real captures converted to format_ (and the sensor's bit depth). */
	std::map<const StackImage *, cv::Mat> captures_;
	TargetScript target_;
	TargetPattern pattern_;
	/* This frame's target: coverage and radiance over target_rect_. */
	cv::Rect target_rect_;
	cv::Mat target_alpha_;
	cv::Mat target_radiance_;
	BoxScript box_;
	/* This frame's box, defocused: coverage and coverage × radiance over box_rect_. */
	cv::Rect box_rect_;
	cv::Mat box_alpha_;
	cv::Mat box_premultiplied_;
};

} /* namespace autoexposure::sim */
