/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/tags/tag_detector.h"

#include <cmath>

#include <opencv2/core.hpp>

#include "tag_families.h"

namespace autoexposure::tags {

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
	apriltag_family_t *family = nullptr;
	void (*destroy)(apriltag_family_t *) = nullptr;
	apriltag_detector_t *detector = nullptr;

	~Impl()
	{
		if (detector)
			apriltag_detector_destroy(detector);
		if (family)
			destroy(family);
	}
};

std::unique_ptr<TagDetector> TagDetector::create(const TagDetectorOptions &options,
						 std::string *error)
{
	std::unique_ptr<TagDetector> d(new TagDetector());
	d->options_ = options;
	d->impl_ = std::make_unique<Impl>();
	Impl &i = *d->impl_;
	const TagFamily *f = find_tag_family(options.family);
	if (!f) {
		*error = "unknown tag family \"" + options.family + "\"";
		return nullptr;
	}
	i.family = f->create();
	i.destroy = f->destroy;
	i.detector = apriltag_detector_create();
	apriltag_detector_add_family_bits(i.detector, i.family, options.max_hamming);
	i.detector->quad_decimate = static_cast<float>(options.decimate);
	i.detector->quad_sigma = static_cast<float>(options.blur);
	i.detector->nthreads = options.threads;
	i.detector->refine_edges = options.refine_edges;
	return d;
}

TagDetector::~TagDetector() = default;

std::vector<TagDetection> TagDetector::detect(const cv::Mat &gray)
{
	std::vector<TagDetection> out;
	if (gray.empty() || gray.type() != CV_8UC1)
		return out;
	/* Without decimation the library blurs its input in place: give it a copy then. */
	cv::Mat own;
	const cv::Mat &input = (options_.blur != 0.0 && options_.decimate == 1.0)
				       ? (own = gray.clone())
				       : gray;
	image_u8_t im = {input.cols, input.rows, static_cast<int32_t>(input.step),
			 const_cast<uint8_t *>(input.ptr<uint8_t>(0))};
	zarray_t *found = apriltag_detector_detect(impl_->detector, &im);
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
		out.push_back(t);
	}
	apriltag_detections_destroy(found);
	return out;
}

} /* namespace autoexposure::tags */
