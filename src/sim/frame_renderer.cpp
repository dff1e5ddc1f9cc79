/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/frame_renderer.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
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
/*
 * Depth planes are this far apart: σ is then within 0.04 · width / 64 of
 * exact (0.4 px at 640 px wide), and a shallow set such as the room is one
 * plane, blurred as cheaply as a scene without depth.
 */
constexpr double kPlaneStepDioptres = 1.0 / 32.0;
/*
 * Memory for the defocused layers of recent focus values, and how many at
 * most: 6 at 640 × 480 gray, 2 at 1280 × 800 gray.
 */
constexpr std::size_t kFocusCacheBytes = std::size_t(16) << 20;
constexpr std::size_t kMaxFocusEntries = 16;
/* Relative spread of σ among planes blurred together (σ is then within 5 % of exact). */
constexpr double kSigmaTolerance = 0.1;

/* How far a blur of σ reaches (the Gaussian's 4σ, the three boxes' ≈ 3σ). */
int blur_reach_px(double sigma_px)
{
	/* Bounded so that a huge σ cannot overflow the int: the frame is far smaller. */
	return !(sigma_px >= kSharpSigmaPx) ? 0 :
		static_cast<int>(std::min(std::ceil(4.0 * sigma_px), 1e9)) + 2;
}

/*
 * defocus_blur of one plane group: above kHalfResolutionSigmaPx at half
 * resolution, where the blur costs a quarter (the area shrink and the
 * bilinear enlargement add ≈ 1 px² of variance, taken off σ²).
 */
constexpr double kHalfResolutionSigmaPx = 4.0;

void blur_plane_group(const cv::Mat &src, cv::Mat *dst, double sigma_px)
{
	if (sigma_px < kHalfResolutionSigmaPx || src.cols < 8 || src.rows < 8) {
		defocus_blur(src, dst, sigma_px);
		return;
	}
	cv::Mat half, blurred;
	cv::resize(src, half, cv::Size((src.cols + 1) / 2, (src.rows + 1) / 2), 0, 0, cv::INTER_AREA);
	defocus_blur(half, &blurred, std::sqrt(sigma_px * sigma_px - 1.0) / 2.0);
	cv::resize(blurred, *dst, src.size(), 0, 0, cv::INTER_LINEAR);
}

/* Length of [a0, a1] ∩ [b0, b1]. */
double overlap(double a0, double a1, double b0, double b1)
{
	return std::max(0.0, std::min(a1, b1) - std::max(a0, b0));
}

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

int FrameRenderer::scene_width() const
{
	return std::max(format_.width,
			static_cast<int>(std::lround(format_.width * motion_.overscan())));
}

void FrameRenderer::prepare_layers()
{
	layers_.clear();
	focus_cache_.clear();
	std::size_t bytes = 0;
	for (SceneLayer &layer : scene_->render_instant(instant_, scene_width(), format_.height)) {
		CachedLayer cached;
		cached.name = layer.name;
		cached.base = format_.format == OutputFormat::Bgr24 ? layer.bgr
								    : luminance_rec709(layer.bgr);
		bytes += cached.base.total() * cached.base.elemSize();
		layers_.push_back(std::move(cached));
	}
	focus_cache_capacity_ = std::clamp<std::size_t>(kFocusCacheBytes / std::max<std::size_t>(bytes, 1),
							1, kMaxFocusEntries);
	prepare_planes();
}

/* Bins the view's 1/z into planes kPlaneStepDioptres apart. */
void FrameRenderer::prepare_planes()
{
	planes_.clear();
	const int width = scene_width(), height = format_.height;
	const cv::Mat depth = scene_->depth(width, height);
	if (depth.empty()) {
		DepthPlane all;
		all.dioptres = 1.0 / kDefaultDepthM;
		all.roi = cv::Rect(0, 0, width, height);
		planes_.push_back(all);
		return;
	}
	CV_Assert(depth.type() == CV_32FC1 && depth.cols == width && depth.rows == height);

	struct Bin {
		double sum = 0.0;
		std::size_t n = 0;
		int x0 = INT32_MAX, y0 = INT32_MAX, x1 = -1, y1 = -1;
	};
	std::map<int, Bin> bins;
	cv::Mat index(height, width, CV_32SC1);
	for (int y = 0; y < height; y++) {
		const float *z = depth.ptr<float>(y);
		int *idx = index.ptr<int>(y);
		for (int x = 0; x < width; x++) {
			/* Bad depths (≤ 0, NaN) are taken as far away rather than crash. */
			const double d = z[x] > 0.0f ? std::min(1.0 / z[x], kMaxDioptres) : 0.0;
			idx[x] = static_cast<int>(std::lround(d / kPlaneStepDioptres));
			Bin &b = bins[idx[x]];
			b.sum += d;
			b.n++;
			b.x0 = std::min(b.x0, x), b.x1 = std::max(b.x1, x);
			b.y0 = std::min(b.y0, y), b.y1 = std::max(b.y1, y);
		}
	}
	for (const auto &[i, b] : bins) {
		DepthPlane p;
		p.dioptres = b.sum / b.n;
		p.roi = cv::Rect(b.x0, b.y0, b.x1 - b.x0 + 1, b.y1 - b.y0 + 1);
		if (bins.size() > 1) {
			cv::compare(index(p.roi), cv::Scalar(i), p.mask, cv::CMP_EQ);
		}
		planes_.push_back(std::move(p));
	}
}

/*
 * Σ over planes of blur_σ(base · plane mask): planes of nearly equal σ are
 * blurred together, sharp ones copied. Energy is kept; at a depth step the far side
 * leaks a little over the near one, as with a real lens' partial occlusion
 * only roughly.
 */
void FrameRenderer::defocus_layer(const cv::Mat &base, const std::vector<double> &sigmas_px,
				  cv::Mat *out) const
{
	if (planes_.size() == 1 && planes_[0].mask.empty()) {
		if (sigmas_px[0] < kSharpSigmaPx)
			*out = base;
		else
			defocus_blur(base, out, sigmas_px[0]);
		return;
	}
	const cv::Rect all(0, 0, base.cols, base.rows);
	std::vector<std::size_t> order(planes_.size());
	for (std::size_t i = 0; i < order.size(); i++)
		order[i] = i;
	std::sort(order.begin(), order.end(),
		  [&](std::size_t a, std::size_t b) { return sigmas_px[a] < sigmas_px[b]; });

	cv::Mat tmp, blurred;
	for (std::size_t g = 0; g < order.size();) {
		std::size_t end = g;
		const double first = sigmas_px[order[g]];
		cv::Rect roi;
		if (first < kSharpSigmaPx) {
			while (end < order.size() && sigmas_px[order[end]] < kSharpSigmaPx)
				end++;
		} else {
			/* Planes whose σ differ by less than kSigmaTolerance are blurred as one. */
			const double reach = std::max(kSharpSigmaPx, kSigmaTolerance * first);
			while (end < order.size() && sigmas_px[order[end]] <= first + reach)
				roi |= planes_[order[end++]].roi;
		}
		const double sigma = (first + sigmas_px[order[end - 1]]) / 2;
		if (g == 0 && end == order.size()) {
			/* One σ for the whole view (focus far from all of it): no masks needed. */
			if (first < kSharpSigmaPx)
				*out = base;
			else
				defocus_blur(base, out, sigma);
			return;
		}
		if (g == 0) {
			out->create(base.size(), base.type());
			out->setTo(cv::Scalar::all(0));
		}
		if (first < kSharpSigmaPx) {
			/* Planes are disjoint and sharp ones come first: a copy is the sum. */
			for (; g < end; g++) {
				const DepthPlane &p = planes_[order[g]];
				base(p.roi).copyTo((*out)(p.roi), p.mask);
			}
			continue;
		}
		const int reach = blur_reach_px(sigma);
		const cv::Rect r = cv::Rect(roi.x - reach, roi.y - reach, roi.width + 2 * reach,
					    roi.height + 2 * reach) & all;
		tmp.create(r.size(), base.type());
		tmp.setTo(cv::Scalar::all(0));
		for (; g < end; g++) {
			const DepthPlane &p = planes_[order[g]];
			base(p.roi).copyTo(tmp(p.roi - r.tl()), p.mask);
		}
		blur_plane_group(tmp, &blurred, sigma);
		cv::Mat dst = (*out)(r);
		dst += blurred;
	}
}

const FrameRenderer::FocusEntry &FrameRenderer::layers_at_focus(double focus)
{
	std::vector<double> sigmas(planes_.size());
	for (std::size_t i = 0; i < planes_.size(); i++)
		sigmas[i] = defocus_sigma_px(planes_[i].dioptres, focus, format_.width);

	for (std::size_t i = 0; i < focus_cache_.size(); i++) {
		if (focus_cache_[i].sigmas_px == sigmas) {
			std::rotate(focus_cache_.begin(), focus_cache_.begin() + i,
				    focus_cache_.begin() + i + 1);
			return focus_cache_.front();
		}
	}
	/* The least recently used entry's buffers are reused: fresh pages cost more than the blur. */
	FocusEntry entry;
	if (focus_cache_.size() >= focus_cache_capacity_) {
		entry = std::move(focus_cache_.back());
		focus_cache_.pop_back();
	}
	entry.sigmas_px = sigmas;
	entry.layers.resize(layers_.size());
	for (std::size_t l = 0; l < layers_.size(); l++) {
		cv::Mat &out = entry.layers[l];
		/* A sharp entry shares the base: never blur into it. */
		if (out.datastart == layers_[l].base.datastart)
			out.release();
		defocus_layer(layers_[l].base, sigmas, &out);
	}
	focus_cache_.insert(focus_cache_.begin(), std::move(entry));
	return focus_cache_.front();
}

/*
 * The box's coverage and coverage × radiance, exact for its axis-aligned
 * squares, then defocused by its own depth.
 */
void FrameRenderer::draw_box(const FrameRequest &request)
{
	box_rect_ = cv::Rect();
	if (!box_.active())
		return;
	const BoxPose p = box_.pose(request.index, format_.width, format_.height);
	const double sigma = defocus_sigma_px(1.0 / p.depth_m, request.settings.focus, format_.width);
	const int reach = blur_reach_px(sigma);
	const double h = p.side_px / 2, hi = h * BoxScript::kInnerFraction;
	const cv::Rect all(0, 0, format_.width, format_.height);
	const int x0 = static_cast<int>(std::floor(p.centre_x - h)) - reach;
	const int y0 = static_cast<int>(std::floor(p.centre_y - h)) - reach;
	const int x1 = static_cast<int>(std::ceil(p.centre_x + h)) + reach;
	const int y1 = static_cast<int>(std::ceil(p.centre_y + h)) + reach;
	const cv::Rect r = cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1) & all;
	if (r.empty() || p.side_px <= 0.0)
		return;

	const double exposure_s = request.settings.exposure_us * 1e-6;
	const double light =
		box_.irradiance() * illumination_.factor(kLayerDaylight, request.index, request.time_s, exposure_s) +
		box_.lamp_irradiance() * illumination_.factor(kLayerLamp, request.index, request.time_s, exposure_s);
	box_alpha_.create(r.height, r.width, CV_32FC1);
	box_premultiplied_.create(r.height, r.width, CV_32FC1);
	for (int y = 0; y < r.height; y++) {
		/* Pixel (x, y) covers [x − ½, x + ½]: centres at integers. */
		const double py = r.y + y;
		const double oy = overlap(py - 0.5, py + 0.5, p.centre_y - h, p.centre_y + h);
		const double iy = overlap(py - 0.5, py + 0.5, p.centre_y - hi, p.centre_y + hi);
		float *alpha = box_alpha_.ptr<float>(y);
		float *pre = box_premultiplied_.ptr<float>(y);
		for (int x = 0; x < r.width; x++) {
			const double px = r.x + x;
			const double outer = oy * overlap(px - 0.5, px + 0.5, p.centre_x - h, p.centre_x + h);
			const double inner = iy * overlap(px - 0.5, px + 0.5, p.centre_x - hi, p.centre_x + hi);
			alpha[x] = static_cast<float>(outer);
			pre[x] = static_cast<float>(light * (box_.white() * (outer - inner) + box_.black() * inner));
		}
	}
	if (sigma >= kSharpSigmaPx) {
		defocus_blur(box_alpha_, &box_alpha_, sigma);
		defocus_blur(box_premultiplied_, &box_premultiplied_, sigma);
	}
	box_rect_ = r;
}

LineSegments FrameRenderer::ground_truth_lines(std::uint64_t frame) const
{
	LineSegments out;
	if (scene_->capture(frame, ExposureSettings()))
		return out;
	const int sw = scene_width();
	const double crop_x = motion_.crop_x(frame, sw - format_.width, format_.height);
	const double w = format_.width - 0.5, h = format_.height - 0.5;
	LineSegments visible;
	for (const LineSegment &s : scene_->lines(sw, format_.height)) {
		const LineSegment shifted{ s.x0_px - crop_x, s.y0_px, s.x1_px - crop_x, s.y1_px };
		LineSegment clipped;
		if (clip_segment(shifted, -0.5, -0.5, w, h, &clipped))
			visible.push_back(clipped);
	}
	if (!box_.active())
		return visible;

	const BoxPose p = box_.pose(frame, format_.width, format_.height);
	const double half = p.side_px / 2;
	for (const LineSegment &s : visible)
		subtract_rect(s, p.centre_x - half, p.centre_y - half, p.centre_x + half,
			      p.centre_y + half, &out);
	for (const LineSegment &s : box_.edges(frame, format_.width, format_.height)) {
		LineSegment clipped;
		if (clip_segment(s, -0.5, -0.5, w, h, &clipped))
			out.push_back(clipped);
	}
	return out;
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

	const double exposure_s = request.settings.exposure_us * 1e-6;
	std::vector<const cv::Mat *> mats;
	std::vector<float> factors;
	const FocusEntry *focused = nullptr;
	for (std::size_t l = 0; l < layers_.size(); l++) {
		const double f = illumination_.factor(layers_[l].name, request.index,
						      request.time_s, exposure_s);
		if (f <= 0.0)
			continue;
		if (!focused)
			focused = &layers_at_focus(request.settings.focus);
		mats.push_back(&focused->layers[l]);
		factors.push_back(static_cast<float>(f));
	}

	draw_box(request);
	draw_target(request);
	const int range = layers_.empty() ? 0 : layers_[0].base.cols - format_.width;
	const int crop_x = motion_.crop_x(request.index, range, format_.height);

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

		if (y >= box_rect_.y && y < box_rect_.y + box_rect_.height) {
			const float *alpha = box_alpha_.ptr<float>(y - box_rect_.y);
			const float *pre = box_premultiplied_.ptr<float>(y - box_rect_.y);
			for (int x = 0; x < box_rect_.width; x++) {
				float *px = row.data() + (box_rect_.x + x) * channels;
				for (int ch = 0; ch < channels; ch++)
					px[ch] = px[ch] * (1.0f - alpha[x]) + pre[x];
			}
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
