/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * Every metric on frames of any size, stride, alignment, bit depth and
 * PixelFormat: meter() (each metering mode), ImageView::crop() and
 * metric_region() (targets of any size), make_working_image(), and on
 * its luma (or on raw floats in [0,1]) gradient_information() and its
 * gamma and cell forms, image_entropy() and noise_estimate(). The first
 * bytes describe the frame and the parameters, the rest are its pixels
 * (repeated to fill it). Frames stay within kMaxBytes (1 MiB).
 */
#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/core.hpp>

#include "autoexposure/controller.h"
#include "autoexposure/image_view.h"
#include "autoexposure/metering.h"
#include "autoexposure/metrics/gradient_information.h"
#include "autoexposure/metrics/image_entropy.h"
#include "autoexposure/metrics/noise_estimate.h"
#include "autoexposure/metrics/working_image.h"
#include "fuzz_input.h"

namespace ae = autoexposure;

namespace {

/* 1 MiB: room for 2048-wide rows and 257-row blocks, fast enough to explore. */
constexpr std::size_t kMaxBytes = 1u << 20;
/* Float sums and their scaling may land a rounding step outside [0, 1]. */
constexpr double kSlack = 1e-5;

int bytes_per_pixel(ae::PixelFormat f)
{
	switch (f) {
	case ae::PixelFormat::Gray16:
		return 2;
	case ae::PixelFormat::Rgb24:
	case ae::PixelFormat::Bgr24:
		return 3;
	case ae::PixelFormat::Rgbx32:
	case ae::PixelFormat::Bgrx32:
	case ae::PixelFormat::Xrgb32:
	case ae::PixelFormat::Xbgr32:
		return 4;
	default:
		return 1;
	}
}

bool unit(double v)
{
	return v >= -kSlack && v <= 1.0 + kSlack;
}

void check_luma_metrics(const cv::Mat &luma, FuzzInput &in)
{
	ae::GradientInformationParams gi;
	if (in.boolean()) {
		gi.delta = in.number();
		gi.lambda = in.number();
	}
	const double information = ae::gradient_information(luma, gi);
	FUZZ_CHECK(unit(information));

	std::vector<double> gammas(in.range(0, 4));
	for (double &g : gammas)
		g = in.boolean() ? in.number() : 0.25 * in.range(1, 16);
	for (double v : ae::gradient_information_gamma(luma, gammas, gi))
		FUZZ_CHECK(unit(v));

	const int cols = static_cast<int>(in.range(0, 40)) - 1;
	const int rows = static_cast<int>(in.range(0, 40)) - 1;
	const std::vector<double> cells = ae::gradient_information_cells(luma, cols, rows, gi);
	FUZZ_CHECK(cells.size() == (cols > 0 && rows > 0 ? std::size_t(cols) * rows : 0u));
	for (double v : cells)
		FUZZ_CHECK(unit(v));

	const int bins = static_cast<int>(in.range(0, 4097)) - 1;
	cv::Mat mask;
	if (in.boolean()) {
		mask.create(luma.size(), CV_8UC1);
		const std::uint8_t pattern = in.take<std::uint8_t>();
		for (int y = 0; y < mask.rows; y++)
			for (int x = 0; x < mask.cols; x++)
				mask.at<std::uint8_t>(y, x) = (pattern >> ((x + y) % 8)) & 1;
	}
	const double entropy = ae::image_entropy(luma, bins, mask);
	FUZZ_CHECK(entropy >= 0.0 && entropy <= std::log2(std::max(bins, 1)) + kSlack);

	ae::NoiseEstimateParams noise;
	if (in.boolean()) {
		noise.homogeneous_percentile = in.number();
		noise.low = in.number();
		noise.high = in.number();
	}
	const double sigma = ae::noise_estimate(luma, noise);
	FUZZ_CHECK(std::isfinite(sigma) && sigma >= 0.0);
}

} /* namespace */

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
	FuzzInput in(data, size);
	const auto format = static_cast<ae::PixelFormat>(in.range(0, 8));
	const int bpp = bytes_per_pixel(format);
	/* Mostly small frames: a 2048² one costs thousands of small ones. */
	int width = static_cast<int>(in.range(0, 7) == 0 ? in.range(0, 2048) : in.range(0, 64));
	int height = static_cast<int>(in.range(0, 7) == 0 ? in.range(0, 2048) : in.range(0, 64));
	/* Mostly a stride that fits, sometimes one a pixel too short. */
	const std::ptrdiff_t stride = static_cast<std::ptrdiff_t>(width) * bpp +
				      static_cast<int>(in.range(0, 64)) - (in.range(0, 15) == 0);
	const int bit_depth = in.range(0, 3) ? (format == ae::PixelFormat::Gray16 ? 16 : 8)
					      : static_cast<int>(in.range(0, 17));
	const int misalign = static_cast<int>(in.range(0, 3));
	if (stride > 0 && static_cast<std::size_t>(stride) * height > kMaxBytes)
		height = static_cast<int>(kMaxBytes / stride);

	/* Pixels: the remaining bytes, repeated; the header bytes if none are left. */
	const std::size_t frame_bytes =
		stride > 0 && height > 0 ? static_cast<std::size_t>(stride) * height : 0;
	std::vector<std::uint8_t> buffer(frame_bytes + misalign + 1);
	const std::size_t header = std::min(size, std::size_t{16});
	const std::uint8_t *pixels = size > header ? data + header : data;
	const std::size_t n_pixels = size > header ? size - header : size;
	for (std::size_t i = 0; n_pixels && i < frame_bytes; i++)
		buffer[misalign + i] = pixels[i % n_pixels];

	ae::ImageView view;
	const std::uint8_t *frame = buffer.data() + misalign;
	if (format == ae::PixelFormat::Gray8)
		view = ae::ImageView::gray8(frame, width, height, stride);
	else if (format == ae::PixelFormat::Gray16)
		view = ae::ImageView::gray16(frame, width, height, stride, bit_depth);
	else
		view = ae::ImageView::packed(format, frame, width, height, stride);
	view.bit_depth = bit_depth;
	const bool valid = view.valid();

	/* The parameters follow the frame description, in the pixel bytes:
	 * the fuzzer changes both together, which is what it should explore. */
	FuzzInput params(pixels, n_pixels);

	ae::MeteringSpec spec;
	spec.mode = static_cast<ae::MeteringMode>(params.range(0, 3));
	if (spec.mode == ae::MeteringMode::Rectangle) {
		spec.rect.x = params.boolean() ? params.number() : params.range(0, 100) / 100.0;
		spec.rect.y = params.boolean() ? params.number() : params.range(0, 100) / 100.0;
		spec.rect.width = params.boolean() ? params.number() : params.range(0, 100) / 100.0;
		spec.rect.height = params.boolean() ? params.number() : params.range(0, 100) / 100.0;
	} else if (spec.mode == ae::MeteringMode::Mask) {
		spec.mask.cols = static_cast<int>(params.range(0, 64));
		spec.mask.rows = static_cast<int>(params.range(0, 64));
		spec.mask.weights.resize(static_cast<std::size_t>(spec.mask.cols) * spec.mask.rows);
		for (float &w : spec.mask.weights)
			w = params.boolean() ? static_cast<float>(params.number())
					     : static_cast<float>(params.range(0, 255));
	}
	const ae::MeteringResult m = ae::meter(view, spec);
	if (!valid)
		FUZZ_CHECK(m.weight == 0.0);
	if (m.weight > 0.0) {
		FUZZ_CHECK(unit(m.mean) && unit(m.saturated_fraction) && unit(m.dark_fraction));
	}

	/* A crop anywhere (also past the edges, at the int limits), and the
	 * gradient methods' region around detected targets of any size. */
	const auto inside = [&](const ae::ImageView &part) {
		if (!part.valid())
			return;
		const std::uint8_t *last = part.row(part.height - 1) +
					   static_cast<std::ptrdiff_t>(part.width) * bpp;
		FUZZ_CHECK(part.data >= frame && last <= frame + frame_bytes);
		const ae::MeteringResult r = ae::meter(part, ae::MeteringSpec());
		FUZZ_CHECK(unit(r.mean));
	};
	const auto coordinate = [&]() {
		return params.boolean() ? params.take<std::int32_t>()
					: static_cast<std::int32_t>(params.range(0, 80)) - 8;
	};
	const int cx = coordinate(), cy = coordinate(), cw = coordinate(), ch = coordinate();
	inside(view.crop(cx, cy, cw, ch));

	/* Corners as the detections event lets them through: finite, of any
	 * size (a box need only overlap the frame); enlarge in its parameter range. */
	ae::TargetList targets(params.range(0, 3));
	for (ae::TargetQuad &t : targets)
		for (double &c : t.corners) {
			c = params.boolean() ? params.number() : params.range(0, 100) / 80.0 - 0.1;
			c = std::isfinite(c) ? c : 0.0;
		}
	ae::FrameContext context;
	context.image = &view;
	context.targets = &targets;
	const double enlarge = 1.0 + params.range(0, 300) / 100.0;
	const int min_pixels = static_cast<int>(params.range(0, 4096));
	inside(ae::metric_region(context, enlarge, min_pixels));

	ae::WorkingImage working;
	const int target_width = static_cast<int>(params.take<std::int16_t>());
	const bool made = ae::make_working_image(view, target_width, &working);
	FUZZ_CHECK(made == valid);
	if (!made)
		return 0;
	FUZZ_CHECK(!working.luma.empty() && working.luma.type() == CV_32FC1);
	FUZZ_CHECK(working.source_width == view.luma_width() &&
		   working.source_height == view.luma_height());
	FUZZ_CHECK(unit(working.saturated_fraction) && unit(working.dark_fraction));
	double lo, hi;
	cv::minMaxLoc(working.luma, &lo, &hi);
	FUZZ_CHECK(lo >= 0.0 && hi <= 1.0 + kSlack);

	if (params.boolean()) {
		check_luma_metrics(working.luma, params);
	} else {
		/* Any floats in [0, 1], denormals included, at the working size. */
		cv::Mat luma(working.luma.size(), CV_32FC1);
		FuzzInput values(pixels, n_pixels);
		for (int y = 0; y < luma.rows; y++)
			for (int x = 0; x < luma.cols; x++) {
				const float v = std::fabs(values.raw_float());
				luma.at<float>(y, x) = std::isfinite(v) ? std::min(v, 1.0f) : 0.0f;
			}
		check_luma_metrics(luma, params);
	}
	return 0;
}
