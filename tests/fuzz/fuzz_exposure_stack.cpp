/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * The exposure-stack loader (ExposureStack::parse, what load() reads
 * exposures.txt with). The input is the list; the images it may name are
 * made once in a temporary folder: 8-bit and 16-bit grey, colour, one of
 * another size, and one that is not an image. An accepted stack must keep
 * the class' promises — images ascending by exposure value, all positive
 * and distinct, all of one size — and nearest() must answer any setting.
 */
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include <unistd.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "autoexposure/sim/exposure_stack.h"
#include "fuzz_input.h"

namespace ae = autoexposure;

namespace {

std::string g_dir;

void make_images()
{
	const char *tmp = std::getenv("TMPDIR");
	std::string tmpl = std::string(tmp && *tmp ? tmp : "/tmp") + "/ae-fuzz-stack-XXXXXX";
	std::vector<char> buf(tmpl.begin(), tmpl.end());
	buf.push_back('\0');
	const char *dir = ::mkdtemp(buf.data());
	if (!dir)
		std::abort();
	g_dir = dir;
	cv::Mat gray8(6, 8, CV_8UC1), gray16(6, 8, CV_16UC1), bgr(6, 8, CV_8UC3), small(4, 4, CV_8UC1);
	cv::randu(gray8, 0, 256);
	cv::randu(gray16, 0, 65536);
	cv::randu(bgr, 0, 256);
	cv::randu(small, 0, 256);
	bool ok = cv::imwrite(g_dir + "/a.png", gray8) && cv::imwrite(g_dir + "/b.png", gray8 / 2) &&
		  cv::imwrite(g_dir + "/c.png", gray16) && cv::imwrite(g_dir + "/d.png", bgr) &&
		  cv::imwrite(g_dir + "/e.png", small) && cv::imwrite(g_dir + "/f.jpg", gray8);
	std::FILE *bad = std::fopen((g_dir + "/bad.png").c_str(), "w");
	ok = ok && bad && std::fputs("not an image", bad) >= 0;
	if (bad)
		std::fclose(bad);
	if (!ok)
		std::abort();
}

void remove_images()
{
	for (const char *f : {"a.png", "b.png", "c.png", "d.png", "e.png", "f.jpg", "bad.png"})
		::unlink((g_dir + "/" + f).c_str());
	::rmdir(g_dir.c_str());
}

} /* namespace */

extern "C" int LLVMFuzzerInitialize(int *argc, char ***argv)
{
	(void)argc;
	(void)argv;
	make_images();
	std::atexit(remove_images);
	return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
	/* Lists longer than this name more images than a stack sensibly has. */
	if (size > 4096)
		return 0;
	const std::string list(reinterpret_cast<const char *>(data), size);
	ae::sim::ExposureStack stack;
	std::string error;
	if (!ae::sim::ExposureStack::parse(g_dir, list, &stack, &error)) {
		FUZZ_CHECK(!error.empty());
		return 0;
	}
	FUZZ_CHECK(!stack.images.empty());
	const cv::Size size0 = stack.images[0].pixels.size();
	double last_ev = 0.0;
	for (const ae::sim::StackImage &im : stack.images) {
		FUZZ_CHECK(im.pixels.size() == size0 && !im.pixels.empty());
		FUZZ_CHECK(std::isfinite(im.exposure_us) && im.exposure_us > 0.0);
		FUZZ_CHECK(std::isfinite(im.gain_db));
		const double ev = im.exposure_value_us();
		FUZZ_CHECK(std::isfinite(ev) && ev > last_ev);
		last_ev = ev;
		FUZZ_CHECK(im.max_code > 0.0 && im.max_code <= 65535.0);
	}
	FuzzInput probe(data, size);
	for (int i = 0; i < 4; i++) {
		ae::ExposureSettings s;
		s.exposure_us = probe.number();
		s.gain_db = probe.number();
		const ae::sim::StackImage &n = stack.nearest(s);
		FUZZ_CHECK(&n >= &stack.images.front() && &n <= &stack.images.back());
	}
	return 0;
}
