/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/setting_latency.h"

#include "autoexposure/sim/gaussian_noise.h"

namespace autoexposure::sim {

namespace {

/* Keeps these draws apart from the pixel noise drawn with the same seed. */
constexpr std::uint64_t kLatencyStream = 0x6c6174656e637921ull;

std::uint64_t key_for(std::uint32_t seed)
{
	return GaussianNoise::mix(GaussianNoise::mix(seed + kLatencyStream));
}

} /* namespace */

SettingLatency::SettingLatency(const LatencyModel &model)
	: model_(model), key_(key_for(model.seed))
{
}

void SettingLatency::set_model(const LatencyModel &model)
{
	if (model.seed != model_.seed)
		key_ = key_for(model.seed);
	model_ = model;
}

void SettingLatency::reset(const ExposureSettings &initial)
{
	new_writes_ = 0;
	last_written_ = initial;
	last_dropped_ = false;
	current_ = initial;
	pending_.clear();
}

double SettingLatency::draw(std::uint64_t index) const
{
	/* The top 53 bits as a double in [0, 1): the same on every platform. */
	return static_cast<double>(GaussianNoise::mix(key_ + index) >> 11) * 0x1p-53;
}

bool SettingLatency::write(std::uint64_t after_frame, const ExposureSettings &settings,
			   bool rewritten)
{
	/* A property set to its value again writes no register; written again
	 * on purpose, it is a new write where the last one was lost (a camera
	 * that took it already has nothing to change). */
	if (settings == last_written_ && !(rewritten && last_dropped_))
		return true;
	last_written_ = settings;

	/* Both draws every time, so one probability does not shift the other's. */
	const std::uint64_t k = new_writes_++;
	const bool dropped = draw(2 * k) < model_.write_drop;
	const bool late = draw(2 * k + 1) < model_.jitter;
	last_dropped_ = dropped;
	if (dropped)
		return false;

	const std::uint64_t land = after_frame + model_.delay_frames + (late ? 1 : 0);
	pending_.push_back({ land, settings });
	return true;
}

ExposureSettings SettingLatency::in_effect(std::uint64_t frame)
{
	/* The newest landed write wins; the older ones, landed or not, can
	 * never show again. */
	auto newest = pending_.end();
	for (auto it = pending_.begin(); it != pending_.end(); ++it) {
		if (it->land_frame <= frame)
			newest = it;
	}
	if (newest != pending_.end()) {
		current_ = newest->settings;
		pending_.erase(pending_.begin(), newest + 1);
	}
	return current_;
}

} /* namespace autoexposure::sim */
