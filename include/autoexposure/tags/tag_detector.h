/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "autoexposure/target_quad.h"

namespace autoexposure::tags {

/** One tag the detector found, corners in pixels of the image it saw. */
struct TagDetection {
	int id = -1;
	int hamming = 0;
	double decision_margin = 0.0;
	double corners[8] = {}; /**< x1 y1 … x4 y4, AprilTag's order (counter-clockwise) */
	double center[2] = {};

	/** Area of the quadrilateral, px² (the thesis' smallest-detected-tag measure). */
	double area_px2() const;
	/** As a controller's target: corners in fractions of a @p width × @p height frame,
	 * confidence m / (1 + m) of the decision margin m, as the apriltag element sends. */
	TargetQuad to_target(int width, int height) const;
};

/** An AprilTag family the detector knows. */
struct TagFamilyInfo {
	const char *name;        /**< the library's, e.g. "tag36h11" */
	const char *description; /**< codes and minimum distance */
};

/** Every family, tag36h11 (the recommended one) first. */
const std::vector<TagFamilyInfo> &tag_families();

struct TagDetectorOptions {
	std::string family = "tag36h11";
	double decimate = 1.0;    /**< quad_decimate: 1, 1.5 or a whole number (others give wrong corners) */
	double blur = 0.0;        /**< quad_sigma */
	int threads = 1;
	bool refine_edges = true;
	int max_hamming = 2;      /**< bits corrected; the family's limit and the decode budget apply */
	double min_margin = 0.0;  /**< detections with a lower decision margin are dropped */
};

/**
 * The AprilTag 3 detector on 8-bit grey images: the apriltag element's, the
 * benchmarks' and the simulator's closed loops'. Not thread-safe: one per
 * thread (its own worker threads aside).
 *
 * The library's hamming decode table holds 3 × (codes × bit combinations)
 * 16-byte entries and exits the process when its allocation fails; two
 * corrected bits of the big families need 4.6–7.5 GB. Above
 * kDecodeTableBudgetBytes fewer bits are corrected (warning()).
 */
class TagDetector
{
public:
	static constexpr std::uint64_t kDecodeTableBudgetBytes = 256ull << 20;
	/** Below this side (after decimation) no tag fits: such images are not searched. */
	static constexpr int kMinSearchSidePx = 8;

	/** nullptr and *error for an unknown family. Building a big family takes seconds. */
	static std::unique_ptr<TagDetector> create(const TagDetectorOptions &options,
						   std::string *error);
	~TagDetector();

	/** decimate 1, 1.5 or whole: the only factors whose corners the library scales right. */
	static bool decimate_supported(double decimate);

	/** Changes what needs no rebuild: decimate, blur, threads, refine_edges, min_margin. */
	void tune(const TagDetectorOptions &options);
	const TagDetectorOptions &options() const { return options_; }

	/** Detects in @p gray (CV_8UC1, any stride), which is left as it came. */
	std::vector<TagDetection> detect(const cv::Mat &gray);

	/** The family's name, as the library spells it. */
	const char *family_name() const;
	/** Bits corrected: max_hamming, or fewer within the decode budget. */
	int corrected_bits() const { return corrected_bits_; }
	/** Bytes of the decode table for @p bits corrected bits of this family. */
	std::uint64_t decode_table_bytes(int bits) const;
	/** Non-empty when fewer bits than asked are corrected: why. */
	const std::string &warning() const { return warning_; }

private:
	TagDetector() = default;
	void start_worker_pool(int threads);

	struct Impl;
	std::unique_ptr<Impl> impl_;
	TagDetectorOptions options_;
	int corrected_bits_ = 0;
	int pool_threads_ = 1;
	std::string warning_;
	cv::Mat scratch_;
};

/** Draws @p tag into @p y (CV_8UC1): its outline, its first corner and its id. */
void draw_tag_overlay(cv::Mat &y, const TagDetection &tag);

} /* namespace autoexposure::tags */
