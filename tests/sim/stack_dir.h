/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

/* Exposure stacks for tests: a temporary folder, and a stack rendered into it. */

#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <ftw.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "autoexposure/sim/exposure_stack.h"
#include "autoexposure/sim/frame_renderer.h"

namespace stack_test {

/** A fresh folder under the test's temporary directory, removed with its contents. */
class TempDir
{
public:
	TempDir()
	{
		std::string tmpl = ::testing::TempDir() + "ae-stack-XXXXXX";
		std::vector<char> buf(tmpl.begin(), tmpl.end());
		buf.push_back('\0');
		if (::mkdtemp(buf.data()))
			path_ = buf.data();
	}
	~TempDir()
	{
		if (!path_.empty())
			::nftw(path_.c_str(), remove_entry, 16, FTW_DEPTH | FTW_PHYS);
	}
	TempDir(const TempDir &) = delete;
	TempDir &operator=(const TempDir &) = delete;

	const std::string &path() const { return path_; }
	std::string operator/(const std::string &name) const { return path_ + "/" + name; }

private:
	static int remove_entry(const char *path, const struct stat *, int, struct FTW *)
	{
		return ::remove(path);
	}
	std::string path_;
};

/**
 * @p scene rendered at each of @p exposures_us (0 dB) through the camera
 * model into @p dir, as ae-make-stack does.
 */
inline bool render_stack(const std::string &dir, const std::string &scene,
			 const std::vector<double> &exposures_us,
			 autoexposure::sim::OutputFormat format, int width, int height,
			 autoexposure::sim::ResponseCurve response =
				 autoexposure::sim::ResponseCurve::Linear,
			 std::uint64_t frame = 0, std::string *error = nullptr)
{
	namespace sim = autoexposure::sim;
	std::string why;
	std::unique_ptr<sim::SceneSource> source = sim::SceneSource::open(scene, &why);
	if (!source)
		return false;
	sim::FrameRenderer r(std::shared_ptr<const sim::SceneSource>(std::move(source)));
	r.set_format({format, width, height});
	sim::SensorParameters p;
	p.bit_depth = 16;
	p.response = response;
	r.set_sensor(p);
	std::vector<autoexposure::ExposureSettings> settings(exposures_us.size());
	for (std::size_t k = 0; k < settings.size(); k++)
		settings[k].exposure_us = exposures_us[k];
	const std::vector<sim::StackImage> images = sim::render_stack(r, settings, frame, 7);
	return sim::write_stack(dir, images, "test stack of " + scene, error ? error : &why);
}

/** Unequal steps over 13 stops (equal ones would leave the recovered response a wiggle). */
inline std::vector<double> wide_exposures_us()
{
	return {50, 120, 250, 600, 1200, 3000, 6000, 15000, 30000, 75000, 150000, 400000};
}

} /* namespace stack_test */
