/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/rig_mosaic.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace autoexposure {

void RigMosaic::clear()
{
	/* The pixels' memory is kept for the next instant. */
	width_ = height_ = 0;
	view_rows_.clear();
	view_targets_.clear();
	targets_.clear();
	metering_ = MeteringSpec();
}

int RigMosaic::seam_rows() const
{
	return std::max(2, width_ / 16);
}

void RigMosaic::add(const ImageView &view, const TargetList *targets)
{
	if (!view.valid())
		return;
	const int lw = view.luma_width(), lh = view.luma_height();
	if (lw <= 0 || lh <= 0)
		return;
	if (width_ == 0)
		width_ = lw;
	const int rows = lw == width_ ? lh
				      : std::max(1, static_cast<int>(std::lround(
							    static_cast<double>(lh) * width_ / lw)));
	const int seam = view_rows_.empty() ? 0 : seam_rows();
	const int first = height_ + seam;
	const std::size_t needed = static_cast<std::size_t>(first + rows) * width_;
	if (pixels_.size() < needed)
		pixels_.resize(needed);
	row_.resize(static_cast<std::size_t>(lw));
	/* Luma to 16 bits through a table (a division per pixel costs more than
	 * the rest of the copy); 16-bit luma is copied as it is. */
	const std::uint32_t max = static_cast<std::uint32_t>(view.luma_max());
	const bool as_is = max == 65535u;
	if (!as_is) {
		scale_.resize(max + 1);
		for (std::uint32_t v = 0; v <= max; v++)
			scale_[v] = static_cast<std::uint16_t>((v * 65535u + max / 2) / max);
	}
	col_.resize(static_cast<std::size_t>(width_));
	for (int x = 0; x < width_; x++)
		col_[x] = static_cast<int>(static_cast<long>(x) * lw / width_);
	for (int y = 0; y < rows; y++) {
		const int sy = rows == lh ? y : std::min(lh - 1, static_cast<int>(
								  static_cast<long>(y) * lh / rows));
		std::uint16_t *out = &pixels_[static_cast<std::size_t>(first + y) * width_];
		if (view.format == PixelFormat::Gray8 && lw == width_) {
			/* 65535 / 255 = 257 exactly: the table's values, vectorised */
			const std::uint8_t *in = view.row(sy);
			for (int x = 0; x < width_; x++)
				out[x] = static_cast<std::uint16_t>(in[x] * 257u);
			continue;
		}
		if (view.format == PixelFormat::Gray16 && as_is && lw == width_) {
			std::memcpy(out, view.row(sy), static_cast<std::size_t>(width_) * 2);
			continue;
		}
		view.luma_row(sy, row_.data());
		if (lw == width_ && as_is)
			std::copy_n(row_.data(), width_, out);
		else if (lw == width_)
			for (int x = 0; x < width_; x++)
				out[x] = scale_[row_[x]];
		else
			for (int x = 0; x < width_; x++)
				out[x] = as_is ? row_[col_[x]] : scale_[row_[col_[x]]];
	}
	/* The seam: from the last row above to the view's first row. */
	if (seam > 0) {
		const std::uint16_t *above = &pixels_[static_cast<std::size_t>(height_ - 1) * width_];
		const std::uint16_t *below = &pixels_[static_cast<std::size_t>(first) * width_];
		for (int s = 0; s < seam; s++) {
			/* below's weight, 16-bit fixed point */
			const std::uint32_t w = static_cast<std::uint32_t>(((s + 1) << 16) / (seam + 1));
			std::uint16_t *out = &pixels_[static_cast<std::size_t>(height_ + s) * width_];
			for (int x = 0; x < width_; x++)
				out[x] = static_cast<std::uint16_t>(
					(above[x] * (65536u - w) + below[x] * w + 32768u) >> 16);
		}
	}
	const int index = static_cast<int>(view_rows_.size());
	view_rows_.emplace_back(first, rows);
	height_ = first + rows;
	if (targets)
		for (const TargetQuad &t : *targets)
			view_targets_.emplace_back(index, t);

	targets_.clear();
	for (const auto &[i, t] : view_targets_) {
		TargetQuad q = t;
		const double top = view_rows_[static_cast<std::size_t>(i)].first;
		const double h = view_rows_[static_cast<std::size_t>(i)].second;
		for (int c = 1; c < 8; c += 2)
			q.corners[c] = (top + t.corners[c] * h) / height_;
		targets_.push_back(q);
	}
	build_metering();
}

void RigMosaic::build_metering()
{
	metering_.mode = MeteringMode::Mask;
	metering_.mask.cols = 1;
	metering_.mask.rows = height_;
	metering_.mask.weights.assign(static_cast<std::size_t>(height_), 0.0f);
	for (const auto &[first, rows] : view_rows_)
		std::fill_n(metering_.mask.weights.begin() + first, rows, 1.0f);
}

ImageView RigMosaic::view() const
{
	if (width_ <= 0 || height_ <= 0)
		return ImageView();
	return ImageView::gray16(pixels_.data(), width_, height_,
				 static_cast<std::ptrdiff_t>(width_) * 2, 16);
}

} /* namespace autoexposure */
