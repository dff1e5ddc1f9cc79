/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/frame_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "autoexposure/sim/defocus_blur.h"
#include "autoexposure/sim/exposure_stack.h"
#include "autoexposure/sim/illumination_script.h"
#include "autoexposure/sim/radiance_file_scene.h"
#include "autoexposure/sim/radiance_statistics.h"

namespace autoexposure::sim {

namespace {

/* Frames with more samples than this are rendered in parallel stripes. */
constexpr std::size_t kParallelSamples = std::size_t(1) << 20;

int channels_of(OutputFormat f)
{
	return f == OutputFormat::Bgr24 ? 3 : 1;
}

} /* namespace */

FrameRenderer::FrameRenderer(std::shared_ptr<const SceneSource> scene)
	: scene_(std::move(scene))
{
	set_sensor(sensor_params_);
}

void FrameRenderer::set_format(const FrameFormat &format)
{
	if (format == format_)
		return;
	format_ = format;
	layers_.clear();
	captures_.clear();
	set_sensor(sensor_params_);
}

void FrameRenderer::set_sensor(const SensorParameters &params)
{
	sensor_params_ = params;
	captures_.clear();
	SensorParameters effective = params;
	if (format_.format != OutputFormat::Gray16)
		effective.bit_depth = 8;
	sensor_.configure(effective);
}

void FrameRenderer::set_motion(const MotionPath &motion)
{
	if (motion.overscan() != motion_.overscan())
		layers_.clear();
	motion_ = motion;
}

void FrameRenderer::set_target(const TargetScript &script, const TargetPattern &pattern)
{
	target_ = script;
	pattern_ = pattern;
	if (!target_.active() || pattern_.cells.empty() || pattern_.cells.type() != CV_8UC1 ||
	    pattern_.cells.rows != pattern_.cells.cols) {
		target_ = TargetScript();
		pattern_ = TargetPattern();
	}
	target_rect_ = cv::Rect();
}

bool FrameRenderer::target_corners(std::uint64_t frame, double out[8]) const
{
	if (!target_.active())
		return false;
	target_.corners(frame, format_.width, format_.height, pattern_.border_inset, out);
	return true;
}

/*
 * Coverage and radiance of the target over the pixels its square touches,
 * 4×4 samples a pixel so a tag only ten pixels wide is drawn as a camera
 * would integrate it.
 */
void FrameRenderer::draw_target(const FrameRequest &request)
{
	target_rect_ = cv::Rect();
	if (!target_.active())
		return;
	const TargetPose p = target_.pose(request.index, format_.width, format_.height);
	const double reach = p.side_px * 0.7072; /* half diagonal */
	const cv::Rect all(0, 0, format_.width, format_.height);
	const int x0 = static_cast<int>(std::floor(p.centre_x - reach));
	const int y0 = static_cast<int>(std::floor(p.centre_y - reach));
	const int x1 = static_cast<int>(std::ceil(p.centre_x + reach));
	const int y1 = static_cast<int>(std::ceil(p.centre_y + reach));
	const cv::Rect r = cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1) & all;
	if (r.empty() || p.side_px <= 0.0)
		return;

	const double exposure_s = request.settings.exposure_us * 1e-6;
	const double light = target_.irradiance() *
			     illumination_.factor(kLayerTarget, request.index, request.time_s,
						  exposure_s);
	const int cells = pattern_.cells.cols;
	const double c = std::cos(p.angle_rad), s = std::sin(p.angle_rad);
	const double to_cells = cells / p.side_px;
	const double black = target_.black(), span = target_.white() - target_.black();
	constexpr int kSub = 4;

	target_alpha_.create(r.height, r.width, CV_32FC1);
	target_radiance_.create(r.height, r.width, CV_32FC1);
	for (int y = 0; y < r.height; y++) {
		float *alpha = target_alpha_.ptr<float>(y);
		float *radiance = target_radiance_.ptr<float>(y);
		for (int x = 0; x < r.width; x++) {
			int hits = 0;
			double reflectance = 0.0;
			for (int sy = 0; sy < kSub; sy++) {
				const double dy = r.y + y + (sy + 0.5) / kSub - p.centre_y;
				for (int sx = 0; sx < kSub; sx++) {
					const double dx = r.x + x + (sx + 0.5) / kSub - p.centre_x;
					const double u = (c * dx - s * dy) * to_cells + cells / 2.0;
					const double v = (s * dx + c * dy) * to_cells + cells / 2.0;
					if (u < 0.0 || v < 0.0 || u >= cells || v >= cells)
						continue;
					hits++;
					reflectance += black + span * pattern_.cells.at<std::uint8_t>(
									static_cast<int>(v), static_cast<int>(u)) /
								       255.0;
				}
			}
			alpha[x] = static_cast<float>(hits) / (kSub * kSub);
			radiance[x] = hits ? static_cast<float>(light * reflectance / hits) : 0.0f;
		}
	}
	target_rect_ = r;
}

std::size_t FrameRenderer::row_bytes() const
{
	const std::size_t bytes = format_.format == OutputFormat::Gray16 ? 2 : 1;
	return static_cast<std::size_t>(format_.width) * channels_of(format_.format) * bytes;
}

void FrameRenderer::prepare()
{
	if (layers_.empty())
		prepare_layers();
}

void FrameRenderer::prepare_layers()
{
	const int scene_width = std::max(format_.width,
		static_cast<int>(std::lround(format_.width * motion_.overscan())));
	for (SceneLayer &layer : scene_->render_instant(instant_, scene_width, format_.height)) {
		CachedLayer cached;
		cached.name = layer.name;
		cached.base = format_.format == OutputFormat::Bgr24 ? layer.bgr
								    : luminance_rec709(layer.bgr);
		layers_.push_back(std::move(cached));
	}
}

const cv::Mat &FrameRenderer::layer_at_focus(CachedLayer &layer, double sigma_px)
{
	if (sigma_px <= 0.0)
		return layer.base;
	if (layer.blurred_sigma_px != sigma_px) {
		defocus_blur(layer.base, &layer.blurred, sigma_px);
		layer.blurred_sigma_px = sigma_px;
	}
	return layer.blurred;
}

void FrameRenderer::render(const FrameRequest &request, std::uint8_t *data,
			   std::ptrdiff_t stride_bytes)
{
	if (const StackImage *real = scene_->capture(request.index, request.settings)) {
		copy_capture(*real, data, stride_bytes);
		return;
	}
	const std::size_t instant = scene_->instant(request.index);
	if (instant != instant_) {
		instant_ = instant;
		layers_.clear();
	}
	prepare();

	const double sigma_px = defocus_sigma_px(request.settings.focus, format_.width);
	const double exposure_s = request.settings.exposure_us * 1e-6;
	std::vector<const cv::Mat *> mats;
	std::vector<float> factors;
	for (CachedLayer &layer : layers_) {
		const double f = illumination_.factor(layer.name, request.index,
						      request.time_s, exposure_s);
		if (f <= 0.0)
			continue;
		mats.push_back(&layer_at_focus(layer, sigma_px));
		factors.push_back(static_cast<float>(f));
	}

	draw_target(request);
	const int range = layers_.empty() ? 0 : layers_[0].base.cols - format_.width;
	const int crop_x = motion_.crop_x(request.index, range);

	const std::size_t samples = row_bytes() * format_.height;
	if (samples < kParallelSamples) {
		render_rows(0, format_.height, request, mats, factors, crop_x, data, stride_bytes);
		return;
	}
	cv::parallel_for_(cv::Range(0, format_.height), [&](const cv::Range &rows) {
		render_rows(rows.start, rows.end, request, mats, factors, crop_x, data, stride_bytes);
	});
}

void FrameRenderer::copy_capture(const StackImage &image, std::uint8_t *data,
				 std::ptrdiff_t stride_bytes)
{
	auto it = captures_.find(&image);
	if (it == captures_.end()) {
		cv::Mat m = image.pixels;
		const int channels = channels_of(format_.format);
		if (m.channels() == 3 && channels == 1)
			cv::cvtColor(m, m, cv::COLOR_BGR2GRAY);
		else if (m.channels() == 1 && channels == 3)
			cv::cvtColor(m, m, cv::COLOR_GRAY2BGR);
		/* Cropped to the aspect, never stretched, as radiance scenes are. */
		if (m.cols != format_.width || m.rows != format_.height)
			m = resample_cover(m, format_.width, format_.height);
		const bool wide = format_.format == OutputFormat::Gray16;
		cv::Mat out;
		m.convertTo(out, wide ? CV_16U : CV_8U, sensor_.max_code() / image.max_code);
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
		if (wide)
			for (int y = 0; y < out.rows; y++)
				for (std::uint16_t &v : cv::Mat_<std::uint16_t>(out.row(y)))
					v = static_cast<std::uint16_t>(v << 8 | v >> 8);
#endif
		it = captures_.emplace(&image, out).first;
	}
	const cv::Mat &out = it->second;
	for (int y = 0; y < format_.height; y++)
		std::memcpy(data + y * stride_bytes, out.ptr(y), row_bytes());
}

void FrameRenderer::render_rows(int y_begin, int y_end, const FrameRequest &request,
				const std::vector<const cv::Mat *> &layers,
				const std::vector<float> &factors, int crop_x,
				std::uint8_t *data, std::ptrdiff_t stride_bytes) const
{
	const int channels = channels_of(format_.format);
	const int n = format_.width * channels;
	const GaussianNoise noise(seed_, request.index);
	std::vector<float> row(n);

	for (int y = y_begin; y < y_end; y++) {
		/* The frame's radiance: the sum of the lit layers inside the crop window. */
		std::fill(row.begin(), row.end(), 0.0f);
		for (std::size_t l = 0; l < layers.size(); l++) {
			const float *src = layers[l]->ptr<float>(y) + crop_x * channels;
			const float f = factors[l];
			for (int i = 0; i < n; i++)
				row[i] += f * src[i];
		}

		if (y >= target_rect_.y && y < target_rect_.y + target_rect_.height) {
			const float *alpha = target_alpha_.ptr<float>(y - target_rect_.y);
			const float *radiance = target_radiance_.ptr<float>(y - target_rect_.y);
			for (int x = 0; x < target_rect_.width; x++) {
				float *px = row.data() + (target_rect_.x + x) * channels;
				for (int ch = 0; ch < channels; ch++)
					px[ch] += alpha[x] * (radiance[x] - px[ch]);
			}
		}

		std::uint8_t *out = data + y * stride_bytes;
		const std::uint64_t first = static_cast<std::uint64_t>(y) * n;
		if (format_.format != OutputFormat::Gray16) {
			sensor_.expose(row.data(), n, request.settings, noise, first, out);
			continue;
		}
		std::uint16_t *out16 = reinterpret_cast<std::uint16_t *>(out);
		sensor_.expose(row.data(), n, request.settings, noise, first, out16);
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
		for (int i = 0; i < n; i++)
			out16[i] = static_cast<std::uint16_t>(out16[i] << 8 | out16[i] >> 8);
#endif
	}
}

} /* namespace autoexposure::sim */
