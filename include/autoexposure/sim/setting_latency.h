/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <deque>

#include "autoexposure/exposure_settings.h"

namespace autoexposure::sim {

/** How a simulated camera takes its settings: late, later at random, or not at all. */
struct LatencyModel {
	unsigned delay_frames = 1;   /**< a write made before frame n is produced is in effect from frame n - 1 + delay_frames (1 = the next frame), like hdrsimsrc's control-delay */
	double jitter = 0.0;         /**< 0..1: chance that a write takes one frame longer than delay_frames */
	double write_drop = 0.0;     /**< 0..1: chance that a write is ignored (the camera keeps its setting until the next write) */
	std::uint32_t seed = 1;      /**< the random draws are deterministic for a seed */

	bool operator==(const LatencyModel &o) const
	{
		return delay_frames == o.delay_frames && jitter == o.jitter &&
		       write_drop == o.write_drop && seed == o.seed;
	}
	bool operator!=(const LatencyModel &o) const { return !(*this == o); }
};

/**
 * The settings a simulated camera really takes each frame with, given the
 * writes made to it. Like DelayedSettings, but from the camera's side: a
 * write may land a frame late (jitter) or never (dropped), the way register
 * writes over GigE or USB do at high frame rates.
 *
 * The k-th new write's draws depend only on the seed and k, so a run is
 * reproducible whatever the frame timing, and changing one probability does
 * not reshuffle the other's draws.
 */
class SettingLatency
{
public:
	explicit SettingLatency(const LatencyModel &model = {});

	/** Writes already in flight keep the frame they land on; new ones follow @p model. */
	void set_model(const LatencyModel &model);
	const LatencyModel &model() const { return model_; }

	/** Forgets everything: frames before any write are taken with @p initial. */
	void reset(const ExposureSettings &initial);

	/**
	 * A write made after frame @p after_frame was produced (so before frame
	 * after_frame + 1). Only a write that differs from the previous write,
	 * or one @p rewritten (the same value written to the camera once more),
	 * is a new write (draws jitter/drop); an unchanged one is ignored.
	 * Returns false when it was dropped.
	 */
	bool write(std::uint64_t after_frame, const ExposureSettings &settings,
		   bool rewritten = false);

	/**
	 * What frame @p frame is taken with: the newest write that has landed by
	 * then. Frames are asked in increasing order.
	 */
	ExposureSettings in_effect(std::uint64_t frame);

private:
	struct Pending {
		std::uint64_t land_frame;
		ExposureSettings settings;
	};

	/** The @p index-th uniform draw in [0, 1) for the current seed. */
	double draw(std::uint64_t index) const;

	LatencyModel model_;
	std::uint64_t key_ = 0;         /**< from model_.seed */
	std::uint64_t new_writes_ = 0;  /**< new writes since reset(): indexes the draws */
	ExposureSettings last_written_; /**< the previous write, dropped or not */
	bool last_dropped_ = false;     /**< the previous new write was dropped */
	ExposureSettings current_;      /**< in effect for the latest frame asked */
	/** Accepted writes not yet landed, oldest first; all newer than current_. */
	std::deque<Pending> pending_;
};

} /* namespace autoexposure::sim */
