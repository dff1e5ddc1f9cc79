/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Scene sources: the procedural room, radiance files, resampling. */
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "autoexposure/sim/illumination_script.h"
#include "autoexposure/sim/procedural_room_scene.h"
#include "autoexposure/sim/radiance_file_scene.h"
#include "autoexposure/sim/radiance_statistics.h"
#include "autoexposure/sim/scene_source.h"

using namespace autoexposure::sim;

namespace {

cv::Mat total_luminance(const SceneLayers &layers)
{
	cv::Mat sum = cv::Mat::zeros(layers[0].bgr.size(), CV_32FC3);
	for (const SceneLayer &l : layers)
		sum += l.bgr;
	return luminance_rec709(sum);
}

const SceneLayer *find_layer(const SceneLayers &layers, const std::string &name)
{
	for (const SceneLayer &l : layers)
		if (l.name == name)
			return &l;
	return nullptr;
}

std::string temp_path(const std::string &name)
{
	const char *dir = std::getenv("TMPDIR");
	return std::string(dir && *dir ? dir : "/tmp") + "/ae-sim-" + std::to_string(getpid()) +
	       "-" + name;
}

} /* namespace */

TEST(ProceduralRoom, AtLeastFourteenStopsAtAnySize)
{
	ProceduralRoomScene room;
	for (cv::Size size : { cv::Size(640, 480), cv::Size(320, 240), cv::Size(1280, 720),
			       cv::Size(480, 480) }) {
		SceneLayers layers = room.render(size.width, size.height);
		ASSERT_EQ(layers.size(), 2u);
		cv::Mat lum = total_luminance(layers);
		ASSERT_EQ(lum.cols, size.width);
		ASSERT_EQ(lum.rows, size.height);
		const double stops = dynamic_range_stops(lum, 1.0, 99.0);
		EXPECT_GE(stops, 14.0) << size;
		/* Mid grey in the middle of the histogram, like the file scenes. */
		const double median = percentile(lum, 50.0);
		EXPECT_GT(median, 0.18 / 1.5) << size;
		EXPECT_LT(median, 0.18 * 1.5) << size;
		RecordProperty("stops_" + std::to_string(size.width) + "x" + std::to_string(size.height),
			       std::to_string(stops));
	}
}

TEST(ProceduralRoom, LampIsASeparateBrightLayer)
{
	ProceduralRoomScene room;
	SceneLayers layers = room.render(640, 480);
	const SceneLayer *day = find_layer(layers, kLayerDaylight);
	const SceneLayer *lamp = find_layer(layers, kLayerLamp);
	ASSERT_TRUE(day && lamp);

	cv::Mat lamp_lum = luminance_rec709(lamp->bgr), day_lum = luminance_rec709(day->bgr);
	double lamp_max, day_max;
	cv::minMaxLoc(lamp_lum, nullptr, &lamp_max);
	cv::minMaxLoc(day_lum, nullptr, &day_max);
	/* The bulb is far brighter than the sky; the lamp lights only part of the room. */
	EXPECT_GT(lamp_max, 1000.0);
	EXPECT_GT(day_max, 50.0);
	EXPECT_LT(day_max, lamp_max);
	const double lit = cv::countNonZero(lamp_lum > 0.01) / double(lamp_lum.total());
	EXPECT_GT(lit, 0.05);
	EXPECT_LT(lit, 0.8);
	/* Bulb pixels are few: a small source. */
	EXPECT_LT(cv::countNonZero(lamp_lum > 1000.0), 0.002 * lamp_lum.total());
	EXPECT_GT(cv::countNonZero(lamp_lum > 1000.0), 0);

	/* Sky is blue-ish, the lamp warm (BGR order). */
	cv::Scalar sky = cv::mean(day->bgr, day_lum > 20.0);
	EXPECT_GT(sky[0], sky[2]);
	cv::Scalar warm = cv::mean(lamp->bgr, lamp_lum > 0.1);
	EXPECT_GT(warm[2], warm[0]);
}

TEST(ProceduralRoom, SameRoomAtEverySize)
{
	ProceduralRoomScene room;
	cv::Mat small = total_luminance(room.render(320, 240));
	cv::Mat large = total_luminance(room.render(640, 480));
	/* The centre of the window, in the same place at both sizes. */
	EXPECT_GT(small.at<float>(60, 160 - 56), 10.0f);
	EXPECT_GT(large.at<float>(120, 320 - 112), 10.0f);
	/* A wider frame shows more room, not a stretched one. */
	cv::Mat wide = total_luminance(room.render(960, 480));
	EXPECT_FLOAT_EQ(wide.at<float>(120, 480 - 112), large.at<float>(120, 320 - 112));
}

TEST(SceneSource, OpensBuiltinAndReportsErrors)
{
	std::string error;
	auto empty = SceneSource::open("", &error);
	ASSERT_TRUE(empty);
	EXPECT_EQ(empty->description(), "builtin:default");
	ASSERT_TRUE(SceneSource::open("builtin:default", &error));

	EXPECT_FALSE(SceneSource::open("builtin:nothing", &error));
	EXPECT_NE(error.find("builtin:nothing"), std::string::npos) << error;

	const std::string missing = temp_path("missing.exr");
	EXPECT_FALSE(SceneSource::open(missing, &error));
	EXPECT_NE(error.find(missing), std::string::npos) << error;

	const std::string junk = temp_path("junk.exr");
	std::ofstream(junk) << "not an image";
	EXPECT_FALSE(SceneSource::open(junk, &error));
	EXPECT_NE(error.find(junk), std::string::npos) << error;
	std::remove(junk.c_str());
}

/* A truncated file says why it cannot be decoded: OpenCV says it only on
 * stderr ("can't read header: unknown exception"). */
TEST(RadianceFileScene, TruncatedFileSaysWhy)
{
	setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 0);
	const cv::Mat img(48, 64, CV_32FC3, cv::Scalar::all(0.3));
	for (const char *ext : { "exr", "pfm" }) {
		const std::string whole = temp_path(std::string("whole.") + ext);
		ASSERT_TRUE(cv::imwrite(whole, img)) << ext;
		std::ifstream in(whole, std::ios::binary);
		const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
		std::remove(whole.c_str());
		const std::string cut = temp_path(std::string("cut.") + ext);
		for (std::size_t size : { bytes.size() - 1, bytes.size() / 2, std::size_t(20) }) {
			std::ofstream(cut, std::ios::binary).write(bytes.data(), size);
			std::string error;
			EXPECT_FALSE(RadianceFileScene::load(cut, &error));
			const std::string words = std::string("a truncated ") +
						  (ext[0] == 'e' ? "OpenEXR file: " : "PFM file: ");
			EXPECT_NE(error.find(words), std::string::npos) << size << " bytes: " << error;
		}
		std::ofstream(cut, std::ios::binary).write(bytes.data(), 0);
		std::string error;
		EXPECT_FALSE(RadianceFileScene::load(cut, &error));
		EXPECT_NE(error.find("the file is empty"), std::string::npos) << error;
		std::remove(cut.c_str());
	}
	const std::string junk = temp_path("junk.hdr");
	std::ofstream(junk) << "not an image";
	std::string error;
	EXPECT_FALSE(RadianceFileScene::load(junk, &error));
	EXPECT_NE(error.find("no image format OpenCV reads"), std::string::npos) << error;
	std::remove(junk.c_str());
}

TEST(RadianceFileScene, CleansAndNormalisesToMidGrey)
{
	/* A grey ramp with the defects of real files: negatives, NaN, +Inf. */
	cv::Mat img(40, 60, CV_32FC3);
	for (int y = 0; y < img.rows; y++)
		for (int x = 0; x < img.cols; x++)
			img.at<cv::Vec3f>(y, x) = cv::Vec3f::all(0.5f + x * 0.1f);
	img.at<cv::Vec3f>(0, 0) = cv::Vec3f(-3.0f, -1.0f, -2.0f);
	img.at<cv::Vec3f>(0, 1) = cv::Vec3f::all(std::numeric_limits<float>::quiet_NaN());
	img.at<cv::Vec3f>(0, 2) = cv::Vec3f::all(std::numeric_limits<float>::infinity());

	const std::string path = temp_path("ramp.pfm");
	ASSERT_TRUE(cv::imwrite(path, img));
	std::string error;
	auto scene = RadianceFileScene::load(path, &error);
	std::remove(path.c_str());
	ASSERT_TRUE(scene) << error;

	const cv::Mat &r = scene->radiance();
	ASSERT_EQ(r.size(), img.size());
	double min_v, max_v;
	cv::minMaxLoc(r.reshape(1), &min_v, &max_v);
	EXPECT_GE(min_v, 0.0);
	EXPECT_TRUE(std::isfinite(max_v));
	EXPECT_EQ(r.at<cv::Vec3f>(0, 0), cv::Vec3f::all(0.0f));
	EXPECT_EQ(r.at<cv::Vec3f>(0, 1), cv::Vec3f::all(0.0f));
	/* +Inf became the largest finite value, 6.4 before scaling. */
	EXPECT_FLOAT_EQ(r.at<cv::Vec3f>(0, 2)[1], r.at<cv::Vec3f>(1, 59)[1]);
	EXPECT_NEAR(percentile(luminance_rec709(r), 50.0), kMidGreyRadiance, 1e-3);
	EXPECT_GT(scene->normalisation(), 0.0);

	/* Rendered as one daylight layer at the requested size. */
	SceneLayers layers = scene->render(30, 30);
	ASSERT_EQ(layers.size(), 1u);
	EXPECT_EQ(layers[0].name, kLayerDaylight);
	EXPECT_EQ(layers[0].bgr.size(), cv::Size(30, 30));
}

TEST(ResampleCover, CropsTheCentreToTheTargetAspect)
{
	/* Left third 1, middle third 2, right third 3. */
	cv::Mat src(100, 300, CV_32FC3);
	src.colRange(0, 100).setTo(cv::Scalar::all(1));
	src.colRange(100, 200).setTo(cv::Scalar::all(2));
	src.colRange(200, 300).setTo(cv::Scalar::all(3));
	cv::Mat square = resample_cover(src, 50, 50);
	ASSERT_EQ(square.size(), cv::Size(50, 50));
	EXPECT_NEAR(cv::mean(square)[0], 2.0, 1e-5);

	cv::Mat big = resample_cover(src, 600, 200);
	EXPECT_EQ(big.size(), cv::Size(600, 200));
	EXPECT_NEAR(big.at<cv::Vec3f>(100, 10)[0], 1.0, 1e-5);
	EXPECT_NEAR(big.at<cv::Vec3f>(100, 590)[0], 3.0, 1e-5);
}

TEST(RadianceFileScene, LoadsARealOpenExrPhotograph)
{
	const char *data = std::getenv("AE_SHARED_DATA");
	if (!data)
		GTEST_SKIP() << "AE_SHARED_DATA is not set: no real HDR scenes to test with";
	const std::string path = std::string(data) + "/hdr/openexr/ScanLines/Desk.exr";
	if (access(path.c_str(), R_OK) != 0)
		GTEST_SKIP() << path << " is not there (the shared data set is optional)";

	std::string error;
	auto scene = SceneSource::open(path, &error);
	ASSERT_TRUE(scene) << error;
	auto *file = dynamic_cast<RadianceFileScene *>(scene.get());
	ASSERT_TRUE(file);
	EXPECT_EQ(file->radiance().size(), cv::Size(644, 874));

	cv::Mat lum = luminance_rec709(file->radiance());
	EXPECT_NEAR(percentile(lum, 50.0), kMidGreyRadiance, 1e-3);
	/* A real HDR scene (the data set's notes say 17.5 stops, measured on
	 * other channels; Rec. 709 luminance after cleaning gives about 15.5). */
	EXPECT_GT(dynamic_range_stops(lum), 14.0);

	SceneLayers layers = scene->render(640, 480);
	ASSERT_EQ(layers.size(), 1u);
	EXPECT_EQ(layers[0].bgr.size(), cv::Size(640, 480));
}
