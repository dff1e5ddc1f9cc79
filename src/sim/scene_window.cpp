/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/scene_window.h"

#include <algorithm>
#include <cmath>

namespace autoexposure::sim {

SceneWindow::SceneWindow(std::shared_ptr<const SceneSource> whole, const NormalizedRect &window)
	: whole_(std::move(whole)), window_(window)
{
}

std::string SceneWindow::description() const
{
	return whole_->description() + ", window " + window_.to_string();
}

cv::Rect SceneWindow::place(int width, int height, cv::Size *whole) const
{
	const int w = std::max(width, static_cast<int>(std::lround(width / window_.width)));
	const int h = std::max(height, static_cast<int>(std::lround(height / window_.height)));
	*whole = cv::Size(w, h);
	const int x = std::clamp(static_cast<int>(std::lround(window_.x * w)), 0, w - width);
	const int y = std::clamp(static_cast<int>(std::lround(window_.y * h)), 0, h - height);
	return cv::Rect(x, y, width, height);
}

SceneLayers SceneWindow::crop(SceneLayers layers, int width, int height) const
{
	cv::Size whole;
	const cv::Rect r = place(width, height, &whole);
	for (SceneLayer &l : layers)
		l.bgr = l.bgr(r).clone();
	return layers;
}

SceneLayers SceneWindow::render(int width, int height) const
{
	cv::Size whole;
	place(width, height, &whole);
	return crop(whole_->render(whole.width, whole.height), width, height);
}

SceneLayers SceneWindow::render_instant(std::size_t instant, int width, int height) const
{
	cv::Size whole;
	place(width, height, &whole);
	return crop(whole_->render_instant(instant, whole.width, whole.height), width, height);
}

cv::Mat SceneWindow::depth(int width, int height) const
{
	cv::Size whole;
	const cv::Rect r = place(width, height, &whole);
	const cv::Mat d = whole_->depth(whole.width, whole.height);
	return d.empty() ? d : d(r).clone();
}

} /* namespace autoexposure::sim */
