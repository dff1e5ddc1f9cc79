/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <vector>

#include "autoexposure/exposure_settings.h"

namespace autoexposure {

/** What one frame at a grid cell measured. */
struct CellMeasure {
	bool valid = false;
	double entropy = 0.0;          /**< entropy of Sobel gradient, bits */
	std::vector<double> histogram; /**< its normalised gradient histogram */
};

/**
 * One round of probe frames: a list of distinct grid cells, requested one
 * per frame in order, each measured on the first frame TAKEN AT it (under
 * a control delay the answers come some frames after the requests). A cell
 * not seen @p timeout frames after its request is asked again, up to
 * @p retries times, then given up, so a lost frame cannot stall the round.
 */
class ProbeSchedule
{
public:
	void start(const std::vector<int> &cells, std::uint64_t timeout = 16, int retries = 2);
	void clear();
	bool started() const { return started_; }
	/** Every cell measured or given up. */
	bool done() const;

	/** Records @p m for @p cell if it is one of the round's cells still waiting; true then. */
	bool offer(int cell, const CellMeasure &m);
	/** The cell to request after @p frame, or −1: wait for the frames in flight. */
	int next(std::uint64_t frame);

	const std::vector<int> &cells() const { return cells_; }
	/** The measure of @p cell in this round; nullptr when not measured (or not in it). */
	const CellMeasure *measure(int cell) const;
	/** Requests made in this round, repeats included. */
	int requests() const { return requests_; }

private:
	struct Entry {
		int cell = -1;
		bool requested = false;
		bool given_up = false;
		int asks = 0;
		std::uint64_t asked_frame = 0;
		CellMeasure measure;
	};

	Entry *find(int cell);
	const Entry *find(int cell) const;

	/* Only the first count_ entries are this round's; the rest keep their
	 * memory (measures' histograms) for the next, so rounds allocate nothing
	 * once the largest has been seen. */
	std::vector<Entry> entries_;
	std::size_t count_ = 0;
	std::vector<int> index_; /**< cell → entry + 1 (0: not in the round), grown to the largest cell */
	std::vector<int> cells_;
	std::size_t next_ = 0;
	std::uint64_t timeout_ = 16;
	int retries_ = 2;
	int requests_ = 0;
	bool started_ = false;
};

/**
 * The last requests and whether each was a probe, to tell whether a frame
 * (by what it was taken with) is a probe frame: the most recent request
 * within the in-flight window whose settings match decides.
 */
class RequestLog
{
public:
	void clear() { entries_.clear(); }
	void push(std::uint64_t frame, const ExposureSettings &s, bool probe);
	/** @p focus_tolerance in focus units; exposure values match within 1 % (ln). */
	bool probe_at(const ExposureSettings &taken_with, std::uint64_t frame,
		      double focus_tolerance) const;

private:
	struct Entry {
		std::uint64_t frame;
		ExposureSettings settings;
		bool probe;
	};
	std::vector<Entry> entries_; /**< oldest first, at most kKeep */
};

} /* namespace autoexposure */
