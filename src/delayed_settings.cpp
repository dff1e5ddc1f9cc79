/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/delayed_settings.h"

namespace autoexposure {

DelayedSettings::DelayedSettings(unsigned control_delay_frames)
{
	set_control_delay(control_delay_frames);
}

void DelayedSettings::reset(const ExposureSettings &initial)
{
	initial_ = initial;
	next_ = 0;
	count_ = 0;
}

void DelayedSettings::set_control_delay(unsigned frames)
{
	/* Keep the history: re-push what is kept, oldest first. */
	std::vector<Entry> kept;
	for (std::size_t i = count_; i > 0; i--)
		kept.push_back(ring_[(next_ + ring_.size() - i) % ring_.size()]);

	delay_ = frames;
	/* The newest request that can be in effect is delay_ frames old; keep
	 * that one and the one before it. */
	ring_.assign(delay_ + 2, Entry{0, {}});
	next_ = 0;
	count_ = 0;
	for (const Entry &e : kept)
		push(e.frame, e.settings);
}

void DelayedSettings::push(std::uint64_t frame, const ExposureSettings &request)
{
	/* The entry about to be overwritten is the oldest: it becomes what was
	 * in effect before every request still in the ring. */
	if (count_ == ring_.size())
		initial_ = ring_[next_].settings;
	ring_[next_] = Entry{frame, request};
	next_ = (next_ + 1) % ring_.size();
	if (count_ < ring_.size())
		count_++;
}

ExposureSettings DelayedSettings::in_effect(std::uint64_t frame) const
{
	/* Newest first: the latest request issued at least delay_ frames earlier. */
	for (std::size_t i = 1; i <= count_; i++) {
		const Entry &e = ring_[(next_ + ring_.size() - i) % ring_.size()];
		if (e.frame + delay_ <= frame)
			return e.settings;
	}
	return initial_;
}

} /* namespace autoexposure */
