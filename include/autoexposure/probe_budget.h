/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstddef>
#include <vector>

namespace autoexposure {

/** The element's default probe-budget: a live pipeline's share (docs/benchmarks.md, issue 22). */
constexpr double kDefaultProbeBudget = 0.1;
/** Frames of the sliding window a probe budget is kept over. */
constexpr int kDefaultProbeBudgetFrames = 100;

/**
 * The largest share of frames a search may spend on probes over a sliding
 * window: one record per frame (what was requested after it), and a probe
 * is allowed only when every window of @p window_frames records that ends
 * with it keeps at most floor(share · window_frames) probes. Requests, not
 * frames, are counted: under a fixed control delay the frames repeat them
 * delay frames later, so each window of frames keeps the bound too.
 * Probes are also spread evenly, at most one per window_frames / cap
 * records, so that a round never blanks a burst of frames for the consumer.
 * The same window tells the share of probe frames seen (share_used()).
 */
class ProbeBudget
{
public:
	explicit ProbeBudget(double share = 1.0, int window_frames = kDefaultProbeBudgetFrames)
	{
		configure(share, window_frames);
	}

	/** Forgets the window; @p share is clamped to 0..1, @p window_frames to ≥ 1. */
	void configure(double share, int window_frames);
	void clear();

	/** share < 1: a request may be refused. */
	bool limited() const { return share_ < 1.0; }
	double share() const { return share_; }
	int window_frames() const { return static_cast<int>(window_.size()); }
	/** The probes any window may hold. */
	int probes_per_window() const { return cap_; }

	/** One more probe recorded now stays within the budget. */
	bool allows() const;
	/** Records one frame: @p probe or not. */
	void record(bool probe);
	/** Probes among the last window_frames() records, as a share of window_frames(). */
	double share_used() const;

private:
	std::vector<unsigned char> window_; /**< ring of the last records, 1: probe */
	std::size_t next_ = 0;
	std::size_t recorded_ = 0; /**< records so far, saturating at the window */
	int probes_ = 0;           /**< probes in the ring */
	std::size_t since_probe_ = 0; /**< records since the last probe */
	std::size_t spacing_ = 1;  /**< records from one probe to the next, at least */
	int cap_ = 0;
	double share_ = 1.0;
};

} /* namespace autoexposure */
