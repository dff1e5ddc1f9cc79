/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <string>
#include <vector>

#include "autoexposure/image_view.h"

namespace autoexposure {

/** A rectangle in fractions of the frame: (0,0) top left, (1,1) bottom right. */
struct NormalizedRect {
	double x = 0.0;
	double y = 0.0;
	double width = 1.0;
	double height = 1.0;

	/** Finite, positive size, and inside [0,1]². */
	bool valid(std::string *error = nullptr) const;
	/** Parses "x,y,width,height"; false (old value untouched) on bad input. */
	static bool parse(const std::string &text, NormalizedRect *out,
			  std::string *error = nullptr);
	std::string to_string() const;
};

/**
 * Weights on a cols×rows grid stretched over the frame; each pixel takes the
 * weight of the cell it falls in. Weights are ≥ 0, not necessarily normalised.
 */
struct WeightMask {
	int cols = 0;
	int rows = 0;
	std::vector<float> weights; /**< row-major, cols·rows values */

	bool valid(std::string *error = nullptr) const;
	/** A 2-D Gaussian bump around the centre (σ = ¼ of each side), 16×16 cells. */
	static WeightMask centre_weighted();
};

enum class MeteringMode { FullFrame, CentreWeighted, Rectangle, Mask };

struct MeteringSpec {
	MeteringMode mode = MeteringMode::FullFrame;
	NormalizedRect rect;  /**< for Rectangle */
	WeightMask mask;      /**< for Mask (and CentreWeighted, filled by meter()) */
};

struct MeteringResult {
	double mean = 0.0;               /**< weighted mean luma, 0..1 of luma_max */
	double saturated_fraction = 0.0; /**< weighted share of samples ≥ 98 % of range */
	double dark_fraction = 0.0;      /**< weighted share of samples ≤ 2 % of range */
	double weight = 0.0;             /**< total weight; 0 means nothing was metered */
};

/**
 * Weighted mean luma of @p image under @p spec. Rectangle metering sums
 * exactly the pixels whose centres fall inside the rectangle.
 */
MeteringResult meter(const ImageView &image, const MeteringSpec &spec);

} /* namespace autoexposure */
