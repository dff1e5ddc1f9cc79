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

void ProbeSchedule::clear()
{
	for (int c : cells_)
		index_[static_cast<std::size_t>(c)] = 0;
	cells_.clear();
	count_ = 0;
	started_ = false;
}

void ProbeSchedule::start(const std::vector<int> &cells, std::uint64_t timeout, int retries)
{
	clear();
	for (int c : cells) {
		if (c < 0)
			continue;
		const std::size_t at = static_cast<std::size_t>(c);
		if (at >= index_.size())
			index_.resize(at + 1, 0);
		if (index_[at] != 0)
			continue; /* distinct cells only */
		if (count_ == entries_.size())
			entries_.emplace_back();
		Entry &e = entries_[count_++];
		e.cell = c;
		e.requested = false;
		e.given_up = false;
		e.asks = 0;
		e.asked_frame = 0;
		e.measure.valid = false; /* its histogram's memory stays */
		index_[at] = static_cast<int>(count_);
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
	for (std::size_t i = 0; i < count_; i++)
		if (!entries_[i].measure.valid && !entries_[i].given_up)
			return false;
	return true;
}

ProbeSchedule::Entry *ProbeSchedule::find(int cell)
{
	if (cell < 0 || static_cast<std::size_t>(cell) >= index_.size() || index_[cell] == 0)
		return nullptr;
	return &entries_[static_cast<std::size_t>(index_[cell] - 1)];
}

const ProbeSchedule::Entry *ProbeSchedule::find(int cell) const
{
	return const_cast<ProbeSchedule *>(this)->find(cell);
}

bool ProbeSchedule::offer(int cell, const CellMeasure &m)
{
	Entry *e = find(cell);
	if (!e || e->measure.valid || e->given_up)
		return false;
	e->measure.entropy = m.entropy;
	e->measure.histogram.assign(m.histogram.begin(), m.histogram.end()); /* memory kept */
	e->measure.valid = true;
	return true;
}

int ProbeSchedule::next(std::uint64_t frame)
{
	/* First pass: every cell once, in order, unless a frame already showed it. */
	while (next_ < count_) {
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
	for (std::size_t i = 0; i < count_; i++) {
		Entry &e = entries_[i];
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
