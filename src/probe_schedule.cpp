/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/probe_schedule.h"

#include <cmath>

namespace autoexposure {

namespace {

/* Requests remembered; the element's longest control delay is 16 frames. */
constexpr std::size_t kKeep = 48;
constexpr std::uint64_t kInFlightFrames = 24;
/* |ln| exposure-value difference within which two settings are the same. */
constexpr double kSameExposure = 0.01;

} /* namespace */

void ProbeSchedule::start(const std::vector<int> &cells, std::uint64_t timeout, int retries)
{
	entries_.clear();
	index_.clear();
	cells_.clear();
	for (int c : cells) {
		if (!index_.emplace(c, entries_.size()).second)
			continue; /* distinct cells only */
		Entry e;
		e.cell = c;
		entries_.push_back(e);
		cells_.push_back(c);
	}
	next_ = 0;
	timeout_ = timeout;
	retries_ = retries;
	requests_ = 0;
	started_ = true;
}

bool ProbeSchedule::done() const
{
	if (!started_)
		return false;
	for (const Entry &e : entries_)
		if (!e.measure.valid && !e.given_up)
			return false;
	return true;
}

ProbeSchedule::Entry *ProbeSchedule::find(int cell)
{
	const auto it = index_.find(cell);
	return it == index_.end() ? nullptr : &entries_[it->second];
}

const ProbeSchedule::Entry *ProbeSchedule::find(int cell) const
{
	const auto it = index_.find(cell);
	return it == index_.end() ? nullptr : &entries_[it->second];
}

bool ProbeSchedule::offer(int cell, const CellMeasure &m)
{
	Entry *e = find(cell);
	if (!e || e->measure.valid || e->given_up)
		return false;
	e->measure = m;
	e->measure.valid = true;
	return true;
}

int ProbeSchedule::next(std::uint64_t frame)
{
	/* First pass: every cell once, in order, unless a frame already showed it. */
	while (next_ < entries_.size()) {
		Entry &e = entries_[next_++];
		if (e.measure.valid)
			continue;
		e.requested = true;
		e.asks = 1;
		e.asked_frame = frame;
		requests_++;
		return e.cell;
	}
	/* Then the ones whose frame never came. */
	for (Entry &e : entries_) {
		if (e.measure.valid || e.given_up || !e.requested || frame - e.asked_frame <= timeout_)
			continue;
		if (e.asks > retries_) {
			e.given_up = true;
			continue;
		}
		e.asks++;
		e.asked_frame = frame;
		requests_++;
		return e.cell;
	}
	return -1;
}

const CellMeasure *ProbeSchedule::measure(int cell) const
{
	const Entry *e = find(cell);
	return e && e->measure.valid ? &e->measure : nullptr;
}

void RequestLog::push(std::uint64_t frame, const ExposureSettings &s, bool probe)
{
	if (entries_.size() >= kKeep)
		entries_.erase(entries_.begin());
	entries_.push_back({frame, s, probe});
}

bool RequestLog::probe_at(const ExposureSettings &taken_with, std::uint64_t frame,
			  double focus_tolerance) const
{
	const double ev = exposure_value_us(taken_with);
	if (!(ev > 0.0))
		return false;
	for (auto it = entries_.rbegin(); it != entries_.rend(); ++it) {
		if (frame >= it->frame && frame - it->frame > kInFlightFrames)
			break;
		const double rev = exposure_value_us(it->settings);
		if (rev > 0.0 && std::fabs(std::log(ev / rev)) <= kSameExposure &&
		    std::fabs(taken_with.focus - it->settings.focus) <= focus_tolerance)
			return it->probe;
	}
	return false;
}

} /* namespace autoexposure */
