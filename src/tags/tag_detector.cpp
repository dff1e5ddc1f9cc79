/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/tags/tag_detector.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/core.hpp>

#include "tag_families.h"

namespace autoexposure::tags {

namespace {

constexpr std::uint64_t kDecodeTableEntryBytes = 16;

/* Mirrors quick_decode_init() of AprilTag 3.3. */
std::uint64_t table_bytes(const apriltag_family_t *tf, int bits)
{
	const std::uint64_t n = tf->ncodes, b = tf->nbits;
	std::uint64_t capacity = n;
	if (bits >= 1)
		capacity += n * b;
	if (bits >= 2)
		capacity += n * b * (b - 1);
	if (bits >= 3)
		capacity += n * b * (b - 1) * (b - 2);
	return 3 * capacity * kDecodeTableEntryBytes;
}

} /* namespace */

double TagDetection::area_px2() const
{
	double twice = 0.0;
	for (int i = 0; i < 4; i++) {
		const int j = (i + 1) % 4;
		twice += corners[2 * i] * corners[2 * j + 1] - corners[2 * j] * corners[2 * i + 1];
	}
	return std::fabs(twice) / 2.0;
}

TargetQuad TagDetection::to_target(int width, int height) const
{
	TargetQuad q;
	for (int c = 0; c < 4; c++) {
		q.corners[2 * c] = corners[2 * c] / width;
		q.corners[2 * c + 1] = corners[2 * c + 1] / height;
	}
	q.id = id;
	q.confidence = decision_margin / (1.0 + decision_margin);
	return q;
}

struct TagDetector::Impl {
	const TagFamily *kind = nullptr;
	apriltag_family_t *family = nullptr;
	apriltag_detector_t *detector = nullptr;

	~Impl()
	{
		/* The detector frees the family's decode table; the family goes after it. */
		if (detector)
			apriltag_detector_destroy(detector);
		if (family)
			kind->destroy(family);
	}
};

bool TagDetector::decimate_supported(double decimate)
{
	/* image_u8_decimate() samples every int(d)-th pixel but the corners are
	 * scaled back by d itself, so only whole factors and its special 1.5 agree. */
	return decimate == 1.5 || (decimate >= 1.0 && decimate == std::floor(decimate));
}

std::unique_ptr<TagDetector> TagDetector::create(const TagDetectorOptions &options,
						 std::string *error)
{
	const TagFamily *f = find_tag_family(options.family);
	if (!f) {
		*error = "unknown tag family \"" + options.family + "\"";
		return nullptr;
	}
	std::unique_ptr<TagDetector> d(new TagDetector());
	d->impl_ = std::make_unique<Impl>();
	Impl &i = *d->impl_;
	i.kind = f;
	i.family = f->create();
	int bits = std::max(0, options.max_hamming);
	while (bits > 0 && table_bytes(i.family, bits) > kDecodeTableBudgetBytes)
		bits--;
	if (bits != options.max_hamming) {
		char text[200];
		std::snprintf(text, sizeof(text),
			      "max-hamming=%d for %s needs a %.1f GB decode table; %d bit(s) are "
			      "corrected instead.",
			      options.max_hamming, f->info.name,
			      table_bytes(i.family, options.max_hamming) / 1e9, bits);
		d->warning_ = text;
	}
	d->corrected_bits_ = bits;
	i.detector = apriltag_detector_create();
	apriltag_detector_add_family_bits(i.detector, i.family, bits);
	d->options_ = options;
	d->tune(options);
	return d;
}

TagDetector::~TagDetector() = default;

const char *TagDetector::family_name() const
{
	return impl_->family->name;
}

std::uint64_t TagDetector::decode_table_bytes(int bits) const
{
	return table_bytes(impl_->family, bits);
}

void TagDetector::tune(const TagDetectorOptions &options)
{
	apriltag_detector_t *td = impl_->detector;
	td->quad_decimate = static_cast<float>(options.decimate);
	td->quad_sigma = static_cast<float>(options.blur);
	td->refine_edges = options.refine_edges;
	const int threads = std::max(1, options.threads);
	if (threads != pool_threads_)
		start_worker_pool(threads);
	options_.decimate = options.decimate;
	options_.blur = options.blur;
	options_.threads = options.threads;
	options_.refine_edges = options.refine_edges;
	options_.min_margin = options.min_margin;
}

/*
 * AprilTag 3.3's worker pool starts its threads without waiting for them,
 * and a worker that starts late, while the first detect is still adding
 * tasks, keeps a pointer into the task array that the next addition
 * reallocates: it then calls freed memory (seen when `threads` changed while
 * streaming on a loaded machine; fixed upstream after 3.3). So a new pool
 * first runs an 8×8 blank frame, whose every stage adds at most 8 tasks —
 * the array's first allocation, never moved — and later frames find its
 * workers parked, so the array grows while no worker reads it.
 */
void TagDetector::start_worker_pool(int threads)
{
	apriltag_detector_t *td = impl_->detector;
	td->nthreads = threads;
	if (threads > 1) {
		static uint8_t blank[8 * 8];
		image_u8_t im = {8, 8, 8, blank};
		const float decimate = td->quad_decimate, sigma = td->quad_sigma;
		td->quad_decimate = 1.0f;
		td->quad_sigma = 0.0f;
		apriltag_detections_destroy(apriltag_detector_detect(td, &im));
		td->quad_decimate = decimate;
		td->quad_sigma = sigma;
	}
	pool_threads_ = threads;
}

std::vector<TagDetection> TagDetector::detect(const cv::Mat &gray)
{
	std::vector<TagDetection> out;
	if (gray.empty() || gray.type() != CV_8UC1)
		return out;
	const double factor = options_.decimate > 1.0 ? options_.decimate : 1.0;
	if (gray.cols < kMinSearchSidePx * factor || gray.rows < kMinSearchSidePx * factor)
		return out;
	/* Without decimation the library blurs (or sharpens) its input in place:
	 * give it a copy then, in a buffer kept from frame to frame. */
	const cv::Mat *input = &gray;
	if (options_.blur != 0.0 && options_.decimate <= 1.0) {
		gray.copyTo(scratch_);
		input = &scratch_;
	}
	image_u8_t im = {input->cols, input->rows, static_cast<int32_t>(input->step),
			 const_cast<uint8_t *>(input->ptr<uint8_t>(0))};
	zarray_t *found = apriltag_detector_detect(impl_->detector, &im);
	out.reserve(static_cast<std::size_t>(zarray_size(found)));
	for (int k = 0; k < zarray_size(found); k++) {
		apriltag_detection_t *det;
		zarray_get(found, k, &det);
		if (det->decision_margin < options_.min_margin)
			continue;
		TagDetection t;
		t.id = det->id;
		t.hamming = det->hamming;
		t.decision_margin = det->decision_margin;
		for (int c = 0; c < 4; c++) {
			t.corners[2 * c] = det->p[c][0];
			t.corners[2 * c + 1] = det->p[c][1];
		}
		t.center[0] = det->c[0];
		t.center[1] = det->c[1];
		out.push_back(t);
	}
	apriltag_detections_destroy(found);
	return out;
}

} /* namespace autoexposure::tags */
