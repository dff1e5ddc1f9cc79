/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/rig.h"

#include <cmath>
#include <cstdlib>

namespace autoexposure {

namespace {

/* Frames of one instant before any frame period is known (no caps frame
 * rate, one frame seen): live cameras started one after another differ by
 * a few milliseconds. */
constexpr std::int64_t kDefaultToleranceNs = 10'000'000;

/* How many frame periods back a frame starts the pairing afresh. */
constexpr std::int64_t kRestartPeriods = 8;

} /* namespace */

Rig::Rig(std::string name) : name_(std::move(name)) {}

double Rig::shutter_factor(double offset_ev)
{
	return std::exp2(offset_ev);
}

Rig::MemberId Rig::join(double offset_ev, Controller *controller)
{
	std::lock_guard<std::mutex> lock(mutex_);
	const MemberId id = next_id_++;
	Member &m = members_[id];
	m.offset_ev = std::isfinite(offset_ev) ? offset_ev : 0.0;
	m.controller = controller;
	return id;
}

void Rig::leave(MemberId id, const std::string &why)
{
	std::lock_guard<std::mutex> lock(mutex_);
	auto it = members_.find(id);
	if (it == members_.end())
		return;
	/* Its controller may go away with it. */
	drop_lead(it->second);
	members_.erase(it);
	spare_.erase(id);
	for (Instant &i : open_)
		i.slots.erase(id);
	warn("Camera " + std::to_string(id) + " left rig \"" + name_ + "\" (" + why + "); " +
		     std::to_string(taking_part()) + " remain.");
	update_members();
	decide_ready();
}

void Rig::set_controller(MemberId id, Controller *controller)
{
	std::lock_guard<std::mutex> lock(mutex_);
	auto it = members_.find(id);
	if (it == members_.end())
		return;
	drop_lead(it->second);
	it->second.controller = controller;
	update_members();
}

void Rig::drop_lead(const Member &m)
{
	if (m.controller && m.controller == lead_) {
		loop_.set_controller(nullptr);
		lead_ = nullptr;
	}
}

void Rig::set_offset(MemberId id, double offset_ev)
{
	std::lock_guard<std::mutex> lock(mutex_);
	auto it = members_.find(id);
	if (it != members_.end() && std::isfinite(offset_ev))
		it->second.offset_ev = offset_ev;
}

void Rig::set_max_wait_frames(unsigned frames)
{
	std::lock_guard<std::mutex> lock(mutex_);
	max_wait_ = frames;
}

void Rig::set_away_after(unsigned instants)
{
	std::lock_guard<std::mutex> lock(mutex_);
	away_after_ = instants < 1 ? 1 : instants;
}

unsigned Rig::joined() const
{
	std::lock_guard<std::mutex> lock(mutex_);
	return static_cast<unsigned>(members_.size());
}

ExposureLimits Rig::limits() const
{
	std::lock_guard<std::mutex> lock(mutex_);
	return loop_.limits();
}

unsigned Rig::taking_part() const
{
	unsigned n = 0;
	for (const auto &[id, m] : members_)
		n += takes_part(m) ? 1 : 0;
	return n;
}

RigDecision Rig::submit(MemberId id, const RigFrame &frame)
{
	std::lock_guard<std::mutex> lock(mutex_);
	auto it = members_.find(id);
	if (it == members_.end())
		return RigDecision();
	Member &m = it->second;
	m.limits = frame.limits;
	m.current = frame.current;
	if (m.away) {
		m.away = false;
		m.missed = 0;
		update_members();
	}
	const bool by_time = frame.timestamp_ns >= 0;
	const std::int64_t key = by_time ? frame.timestamp_ns : static_cast<std::int64_t>(frame.frame);
	if (frame.period_ns > 0)
		m.period_ns = frame.period_ns;
	else if (by_time && m.last_timestamp >= 0 && frame.timestamp_ns > m.last_timestamp)
		m.period_ns = frame.timestamp_ns - m.last_timestamp;
	if (by_time)
		m.last_timestamp = frame.timestamp_ns;
	const std::int64_t tolerance =
		by_time ? (m.period_ns > 0 ? m.period_ns / 2 : kDefaultToleranceNs) : 0;

	auto same = [&](const Instant &i) {
		return i.by_time == by_time &&
		       std::llabs(i.key - key) <= std::max(tolerance, i.tolerance);
	};
	Instant *instant = nullptr;
	for (Instant &i : open_)
		if (same(i)) {
			instant = &i;
			break;
		}
	/* Far behind the newest instant decided: time started again (a new
	 * segment, frame numbers from 0), not a late frame. */
	const std::int64_t period = by_time ? std::max<std::int64_t>(2 * tolerance, 1) : 1;
	if (!instant && have_decided_ && decided_by_time_ == by_time &&
	    key < decided_key_ - kRestartPeriods * period) {
		open_.clear();
		have_decided_ = false;
	}
	if (!instant) {
		if (have_decided_ && decided_by_time_ == by_time && key <= decided_key_ + tolerance) {
			/* A camera's first frames may predate its joining: not news. */
			if (!m.paired)
				return answer(id, key, by_time, tolerance);
			late_frames_++;
			if (!warned_late_)
				warn("Camera " + std::to_string(id) + " of rig \"" + name_ +
				     "\" delivered a frame after its instant was decided without it "
				     "(max-wait " + std::to_string(max_wait_) +
				     " frames); such frames are not metered.");
			warned_late_ = true;
			return answer(id, key, by_time, tolerance);
		}
		auto pos = open_.begin();
		while (pos != open_.end() && pos->key < key)
			++pos;
		Instant fresh;
		fresh.key = key;
		fresh.by_time = by_time;
		fresh.tolerance = tolerance;
		instant = &*open_.insert(pos, std::move(fresh));
	}
	m.paired = true;
	Slot &slot = instant->slots[id];
	auto spare = spare_.find(id);
	if (spare != spare_.end()) {
		slot.copy = std::move(spare->second);
		spare_.erase(spare);
	}
	slot.copy.clear();
	if (frame.image && frame.image->valid())
		slot.copy.add(*frame.image, frame.targets);
	slot.ready = frame.ready;
	slot.has_reported = frame.reported != nullptr;
	if (frame.reported)
		slot.reported = *frame.reported;
	decide_ready();
	return answer(id, key, by_time, tolerance);
}

void Rig::decide_ready()
{
	while (!open_.empty()) {
		Instant &front = open_.front();
		bool complete = true;
		for (const auto &[id, m] : members_)
			if (takes_part(m) && !front.slots.count(id))
				complete = false;
		if (!complete && open_.size() <= max_wait_ + 1u)
			break;
		decide(front);
		have_decided_ = true;
		decided_key_ = front.key;
		decided_by_time_ = front.by_time;
		for (auto &[id, slot] : front.slots)
			if (members_.count(id))
				spare_[id] = std::move(slot.copy);
		open_.pop_front();
	}
}

void Rig::decide(Instant &instant)
{
	bool partial = false;
	for (auto &[id, m] : members_) {
		if (!takes_part(m))
			continue;
		if (instant.slots.count(id)) {
			m.missed = 0;
			continue;
		}
		partial = true;
		if (++m.missed >= away_after_) {
			m.away = true;
			warn("Camera " + std::to_string(id) + " of rig \"" + name_ + "\" sent no frame for " +
			     std::to_string(m.missed) +
			     " instants: the rig decides without it until it sends again.");
		}
	}
	update_members();

	/* A camera that cannot be written yet would start late: wait for it (bounded). */
	for (const auto &[id, slot] : instant.slots) {
		Member &m = members_.at(id);
		if (!slot.ready && m.unready++ < kReadyWait) {
			present_ = static_cast<unsigned>(instant.slots.size());
			partial_ = partial;
			return;
		}
	}

	mosaic_.clear();
	bool all_reported = !instant.slots.empty();
	const ExposureSettings *reported = nullptr;
	ExposureSettings reported_rig;
	const Member *first = nullptr;
	for (const auto &[id, slot] : instant.slots) {
		const Member &m = members_.at(id);
		if (!slot.ready)
			continue;
		if (!first)
			first = &m;
		if (slot.copy.views() > 0)
			mosaic_.add(slot.copy.view(), &slot.copy.targets());
		if (!slot.has_reported)
			all_reported = false;
		else if (!reported) {
			reported_rig = slot.reported;
			reported_rig.exposure_us /= shutter_factor(m.offset_ev);
			reported = &reported_rig;
		}
	}
	if (!all_reported)
		reported = nullptr;
	/* Frames taken with different settings: no setting to judge. */
	bool mismatched = false;
	if (reported)
		for (const auto &[id, slot] : instant.slots) {
			if (!slot.ready)
				continue;
			ExposureSettings r = slot.reported;
			r.exposure_us /= shutter_factor(members_.at(id).offset_ev);
			if (std::fabs(r.exposure_us - reported->exposure_us) > 1e-6 * reported->exposure_us ||
			    std::fabs(r.gain_db - reported->gain_db) > 1e-6)
				mismatched = true;
		}
	if (mismatched)
		mismatched_instants_++;

	if (!loop_.started() && first) {
		ExposureSettings start = first->current;
		start.exposure_us /= shutter_factor(first->offset_ev);
		settings_ = loop_.start(start, false);
		decision_id_++;
	}
	const ImageView view = mosaic_.view();
	LoopInput in;
	in.image = view.valid() && !mismatched ? &view : nullptr;
	in.metering = &mosaic_.metering();
	in.reported = reported;
	in.targets = &mosaic_.targets();
	const LoopStep step = loop_.process(in);
	if (!step.warning.empty())
		warn(step.warning);
	output_ = step.output;
	if (step.output.has_request && step.output.request != settings_) {
		settings_ = step.output.request;
		decision_id_++;
	}
	record_decision(instant);
	present_ = static_cast<unsigned>(instant.slots.size());
	partial_ = partial;
	instants_++;
	if (partial)
		partial_instants_++;
}

void Rig::update_members()
{
	ExposureLimits limits, first_limits;
	bool any = false;
	Controller *lead = nullptr;
	for (const auto &[id, m] : members_) {
		if (!lead && m.controller)
			lead = m.controller;
		if (!takes_part(m))
			continue;
		ExposureLimits shifted = m.limits;
		const double f = shutter_factor(m.offset_ev);
		shifted.exposure_min_us /= f;
		shifted.exposure_max_us /= f;
		if (!any)
			first_limits = limits = shifted;
		else
			limits = limits.intersect(shifted);
		any = true;
	}
	if (!any)
		return;
	limits_empty_ = !limits.valid();
	if (limits_empty_) {
		if (!warned_empty_)
			warn("The limits of rig \"" + name_ + "\"'s cameras (exposure offsets applied) "
			     "do not overlap: the rig decides within the first camera's, and the "
			     "others are clamped to their own.");
		warned_empty_ = true;
		limits = first_limits;
	} else {
		warned_empty_ = false;
	}
	bool restart = false;
	if (limits != loop_.limits()) {
		loop_.set_limits(limits);
		restart = true;
	}
	if (lead != lead_) {
		loop_.set_controller(lead);
		lead_ = lead;
		restart = true;
	}
	if (restart && loop_.started()) {
		loop_.reconfigure(settings_);
		settings_ = loop_.limits().clamp(settings_);
	}
}

void Rig::record_decision(const Instant &instant)
{
	const std::uint64_t newest = decided_.empty() ? settled_.id : decided_.back().id;
	if (decision_id_ == newest)
		return;
	Decided d;
	d.id = decision_id_;
	d.settings = settings_;
	d.by_time = instant.by_time;
	d.after_key = instant.key;
	for (const Instant &i : open_)
		if (i.by_time == instant.by_time)
			d.after_key = std::max(d.after_key, i.key);
	decided_.push_back(d);
	/* Older ones are taken by every frame by now (max-wait bounds the spread). */
	while (decided_.size() > max_wait_ + 3u) {
		settled_ = decided_.front();
		decided_.pop_front();
	}
}

RigDecision Rig::answer(MemberId id, std::int64_t key, bool by_time, std::int64_t tolerance)
{
	const Decided *take = &settled_;
	for (auto it = decided_.rbegin(); it != decided_.rend(); ++it)
		if (it->by_time != by_time || key > it->after_key + tolerance) {
			take = &*it;
			break;
		}
	RigDecision d;
	const Member &m = members_.at(id);
	d.id = take->id;
	d.settings = take->settings;
	d.request = take->settings;
	d.request.exposure_us *= shutter_factor(m.offset_ev);
	d.request = m.limits.clamp(d.request);
	d.output = output_;
	d.members = taking_part();
	d.present = present_;
	d.partial = partial_;
	d.limits_empty = limits_empty_;
	d.instants = instants_;
	d.partial_instants = partial_instants_;
	d.late_frames = late_frames_;
	d.mismatched_instants = mismatched_instants_;
	for (const std::string &w : warnings_)
		d.warning += (d.warning.empty() ? "" : " ") + w;
	warnings_.clear();
	return d;
}

RigRegistry &RigRegistry::instance()
{
	static RigRegistry registry;
	return registry;
}

std::shared_ptr<Rig> RigRegistry::rig(const std::string &group)
{
	if (group.empty())
		return nullptr;
	std::lock_guard<std::mutex> lock(mutex_);
	std::weak_ptr<Rig> &slot = rigs_[group];
	std::shared_ptr<Rig> rig = slot.lock();
	if (!rig) {
		rig = std::make_shared<Rig>(group);
		slot = rig;
	}
	return rig;
}

} /* namespace autoexposure */
