/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * The AprilTag detector the apriltag element, the closed loops and the
 * benchmarks share (tags::TagDetector): its families, the decode-table
 * budget, decimation factors, an image left as it came, and the overlay.
 */
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "autoexposure/tags/apriltag_pattern.h"
#include "autoexposure/tags/tag_detector.h"

using namespace autoexposure;

namespace {

/* Tag @p id of tag36h11 at 20 px a cell, on white, 280 × 280 px. */
cv::Mat tag_image(int id)
{
	sim::TargetPattern p;
	std::string error;
	EXPECT_TRUE(tags::apriltag_pattern("tag36h11", id, &p, &error)) << error;
	cv::Mat big;
	cv::resize(p.cells, big, cv::Size(200, 200), 0, 0, cv::INTER_NEAREST);
	cv::Mat image(280, 280, CV_8UC1, cv::Scalar(255));
	big.copyTo(image(cv::Rect(40, 40, 200, 200)));
	return image;
}

} /* namespace */

TEST(TagDetector, EveryFamilyBuildsAndTheFirstIsTag36h11)
{
	const std::vector<tags::TagFamilyInfo> &all = tags::tag_families();
	ASSERT_EQ(all.size(), 9u);
	EXPECT_STREQ(all[0].name, "tag36h11");
	for (const tags::TagFamilyInfo &f : all) {
		tags::TagDetectorOptions o;
		o.family = f.name;
		o.max_hamming = 0;
		std::string error;
		auto d = tags::TagDetector::create(o, &error);
		ASSERT_TRUE(d) << f.name << ": " << error;
		EXPECT_STREQ(d->family_name(), f.name);
		EXPECT_TRUE(d->warning().empty());
	}
	tags::TagDetectorOptions unknown;
	unknown.family = "qr";
	std::string error;
	EXPECT_FALSE(tags::TagDetector::create(unknown, &error));
	EXPECT_NE(error.find("qr"), std::string::npos);
}

TEST(TagDetector, ABigFamilyCorrectsFewerBitsWithinTheBudget)
{
	/* Two bits of Circle49h12 need a 7.4 GB table; one bit 157 MB. */
	tags::TagDetectorOptions o;
	o.family = "tagCircle49h12";
	o.max_hamming = 2;
	std::string error;
	auto d = tags::TagDetector::create(o, &error);
	ASSERT_TRUE(d) << error;
	EXPECT_EQ(d->corrected_bits(), 1);
	EXPECT_LE(d->decode_table_bytes(1), tags::TagDetector::kDecodeTableBudgetBytes);
	EXPECT_GT(d->decode_table_bytes(2), tags::TagDetector::kDecodeTableBudgetBytes);
	EXPECT_NE(d->warning().find("max-hamming=2"), std::string::npos) << d->warning();
}

TEST(TagDetector, OnlyDecimationFactorsWhoseCornersComeOutRight)
{
	for (double d : {1.0, 1.5, 2.0, 3.0, 4.0})
		EXPECT_TRUE(tags::TagDetector::decimate_supported(d)) << d;
	for (double d : {0.5, 1.25, 2.5, 0.0, -2.0})
		EXPECT_FALSE(tags::TagDetector::decimate_supported(d)) << d;
}

/* Blur without decimation is done in place by the library: the caller's
 * image must stay as it came; the tag is found all the same. */
TEST(TagDetector, FindsTheTagAndLeavesTheImageAlone)
{
	const cv::Mat image = tag_image(3);
	const cv::Mat before = image.clone();
	tags::TagDetectorOptions o;
	o.blur = 0.8;
	std::string error;
	auto d = tags::TagDetector::create(o, &error);
	ASSERT_TRUE(d) << error;
	const std::vector<tags::TagDetection> found = d->detect(image);
	ASSERT_EQ(found.size(), 1u);
	EXPECT_EQ(found[0].id, 3);
	EXPECT_NEAR(found[0].center[0], 140.0, 1.0);
	EXPECT_NEAR(found[0].center[1], 140.0, 1.0);
	EXPECT_EQ(cv::norm(image, before, cv::NORM_INF), 0.0);

	/* Too small to hold a tag after decimation: not searched. */
	o.decimate = 2.0;
	d->tune(o);
	EXPECT_TRUE(d->detect(image(cv::Rect(0, 0, 15, 15))).empty());
	EXPECT_EQ(d->detect(image).size(), 1u);
}

TEST(TagDetector, TheOverlayDrawsOnTheTagAndSurvivesWildCorners)
{
	cv::Mat image = tag_image(7);
	std::string error;
	auto d = tags::TagDetector::create({}, &error);
	ASSERT_TRUE(d) << error;
	const std::vector<tags::TagDetection> found = d->detect(image);
	ASSERT_EQ(found.size(), 1u);
	const cv::Mat before = image.clone();
	tags::draw_tag_overlay(image, found[0]);
	cv::Mat changed;
	cv::compare(image, before, changed, cv::CMP_NE);
	EXPECT_GT(cv::countNonZero(changed), 200);
	/* Only near the tag: nothing in the white margin's outer 20 px. */
	EXPECT_EQ(cv::countNonZero(changed(cv::Rect(0, 0, 280, 20))), 0);

	tags::TagDetection wild = found[0];
	for (double &c : wild.corners)
		c = 1e300;
	wild.center[0] = -1e300;
	tags::draw_tag_overlay(image, wild);
	SUCCEED() << "drawn without a crash";
}
