/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <vector>

#include "autoexposure/image_view.h"
#include "autoexposure/metering.h"
#include "autoexposure/target_quad.h"

namespace autoexposure {

/**
 * The views of one rig instant as one image, so that every controller's
 * metric covers all of them without knowing of rigs: the views' luma,
 * scaled to 16 bits, stacked top to bottom at one width (a view of another
 * width is resampled, nearest neighbour, keeping its aspect).
 *
 * Between two views a seam of seam_rows() rows blends linearly from the
 * last row of one to the first row of the next: a hard step there would be
 * an edge of no scene, and the gradient metrics would count it. The seam's
 * gradient is the step spread over width / 16 rows, below Shim's δ and
 * negligible squared; its pixels are left out of metering() (mean
 * brightness is exactly the pixel-weighted mean of the views) but the
 * gradient methods' rank and cell statistics see them as flat pixels.
 */
class RigMosaic
{
public:
	void clear();
	/** Appends @p view (valid) and its targets (fractions of that view; may be nullptr). */
	void add(const ImageView &view, const TargetList *targets);

	/** The stacked views (Gray16, 16 bits); invalid while empty. */
	ImageView view() const;
	/** Full-frame metering of the views, the seams weighted 0. */
	const MeteringSpec &metering() const { return metering_; }
	/** Every view's targets in fractions of view(). */
	const TargetList &targets() const { return targets_; }
	int views() const { return static_cast<int>(view_rows_.size()); }
	int seam_rows() const;
	/** The first row of view @p i in view(). */
	int view_row(int i) const { return view_rows_[static_cast<std::size_t>(i)].first; }

private:
	void build_metering();

	int width_ = 0;
	int height_ = 0;
	std::vector<std::uint16_t> pixels_;
	std::vector<std::uint16_t> row_;
	std::vector<std::uint16_t> scale_; /* luma to 16 bits */
	std::vector<int> col_;             /* the source column of each column */
	std::vector<std::pair<int, int>> view_rows_; /* first row, rows */
	/* Targets as added, in fractions of their view, with the view's index. */
	std::vector<std::pair<int, TargetQuad>> view_targets_;
	TargetList targets_;
	MeteringSpec metering_;
};

} /* namespace autoexposure */
