/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <memory>

#include "autoexposure/metering.h"
#include "autoexposure/sim/scene_source.h"

namespace autoexposure::sim {

/**
 * A part of another scene: the camera sees @p window (fractions of the
 * whole view) of it, so that several cameras look at different parts of
 * one scene (a rig). The whole scene is rendered at the frame's size
 * divided by the window's, then cropped; its aspect is that of the
 * window's whole, as for any view (SceneSource::render).
 * Exposure stacks replayed as captured (nearest mode) are not cropped, and
 * a window has no line ground truth.
 */
class SceneWindow : public SceneSource
{
public:
	SceneWindow(std::shared_ptr<const SceneSource> whole, const NormalizedRect &window);

	std::string description() const override;
	SceneLayers render(int width, int height) const override;
	cv::Mat depth(int width, int height) const override;
	std::size_t instant(std::uint64_t frame) const override { return whole_->instant(frame); }
	SceneLayers render_instant(std::size_t instant, int width, int height) const override;
	const StackImage *capture(std::uint64_t frame, const ExposureSettings &settings) const override
	{
		return whole_->capture(frame, settings);
	}
	std::vector<ExposureSettings> captured_settings(std::uint64_t frame) const override
	{
		return whole_->captured_settings(frame);
	}

private:
	/* The whole's size for a @p width × @p height window, and the window's place in it. */
	cv::Rect place(int width, int height, cv::Size *whole) const;
	SceneLayers crop(SceneLayers layers, int width, int height) const;

	std::shared_ptr<const SceneSource> whole_;
	NormalizedRect window_;
};

} /* namespace autoexposure::sim */
