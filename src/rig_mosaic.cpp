/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/rig_mosaic.h"

#include <algorithm>
#include <cmath>

namespace autoexposure {

void RigMosaic::clear()
{
	width_ = height_ = 0;
	pixels_.clear();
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
	pixels_.resize(static_cast<std::size_t>(first + rows) * width_);
	row_.resize(static_cast<std::size_t>(lw));
	const std::uint32_t max = static_cast<std::uint32_t>(view.luma_max());
	for (int y = 0; y < rows; y++) {
		const int sy = rows == lh ? y : std::min(lh - 1, static_cast<int>(
								  static_cast<long>(y) * lh / rows));
		view.luma_row(sy, row_.data());
		std::uint16_t *out = &pixels_[static_cast<std::size_t>(first + y) * width_];
		for (int x = 0; x < width_; x++) {
			const int sx = lw == width_ ? x : static_cast<int>(static_cast<long>(x) * lw / width_);
			out[x] = static_cast<std::uint16_t>(
				(static_cast<std::uint32_t>(row_[sx]) * 65535u + max / 2) / max);
		}
	}
	/* The seam: from the last row above to the view's first row. */
	if (seam > 0) {
		const std::uint16_t *above = &pixels_[static_cast<std::size_t>(height_ - 1) * width_];
		const std::uint16_t *below = &pixels_[static_cast<std::size_t>(first) * width_];
		for (int s = 0; s < seam; s++) {
			const double t = (s + 1.0) / (seam + 1.0);
			std::uint16_t *out = &pixels_[static_cast<std::size_t>(height_ + s) * width_];
			for (int x = 0; x < width_; x++)
				out[x] = static_cast<std::uint16_t>(
					std::lround(above[x] + t * (double(below[x]) - above[x])));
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
