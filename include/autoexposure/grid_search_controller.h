/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <vector>

#include "autoexposure/controller.h"
#include "autoexposure/metrics/working_image.h"
#include "autoexposure/probe_budget.h"
#include "autoexposure/probe_schedule.h"
#include "autoexposure/setting_grid.h"

namespace autoexposure {

/**
 * What the sweep and the particle filter share: a SettingGrid of exposure
 * × focus levels, rounds of probe frames at grid cells (ProbeSchedule, one
 * request per frame, each frame matched by what it was taken with), each
 * frame measured by the entropy of its Sobel gradient, and between rounds
 * hold-frames frames at the round's estimate (the decision). A decision is
 * one round plus its hold; frames taken at a probe setting are flagged
 * ControllerOutput::probe, those at the estimate are not.
 *
 * The metric of every output is the frame's entropy of Sobel gradient
 * (bits over `bins` bins of the magnitude, full scale 4√2, at the working
 * width). States: Probing during a round, Converged while holding, Locked
 * while holding past hold-frames without probes (keep_holding()).
 *
 * With a probe budget below 1 (set_probe_budget()), every round after the
 * first asks for a probe only when ProbeBudget allows one and holds the
 * estimate on the other frames: a round takes longer instead.
 */
class GridSearchController : public Controller
{
public:
	GridSearchController();

	void configure(const ExposureLimits &limits, const ExposureSettings &start) override;
	ControllerOutput process(const FrameContext &frame) override;
	void set_probe_budget(double share) override;

	const SettingGrid &grid() const { return grid_; }
	/** Decisions (rounds finished) so far. */
	int decisions() const { return decisions_; }
	/** Frames from the start of the last finished round to its end. */
	int last_round_frames() const { return last_round_frames_; }
	/** Distinct cells of the last finished round. */
	int last_round_cells() const { return last_round_cells_; }
	/** Frames flagged probe so far. */
	std::uint64_t probe_frames() const { return probe_frames_; }
	/** The settings held between rounds (the last decision). */
	const ExposureSettings &estimate() const { return estimate_; }
	/** The measure of the frame last processed. */
	const CellMeasure &last_measure() const { return last_measure_; }

	/** The measure of @p luma01 with this controller's bins. */
	CellMeasure measure(const cv::Mat &luma01) const;
	/** The same into @p m, its histogram's memory kept. */
	void measure(const cv::Mat &luma01, CellMeasure *m) const;

protected:
	/** Cells of the round after a hold (and of the first round). */
	virtual void next_round(std::vector<int> *cells) = 0;
	/** A round ended: set estimate_ from its measures. */
	virtual void finish_round(const ProbeSchedule &round) = 0;
	/** A frame taken with the estimate while holding; true ends the hold early. */
	virtual bool held_frame(const CellMeasure &m) { (void)m; return false; }
	/** Called from configure() after the grid is set. */
	virtual void reset() {}
	/** True: hold the estimate past hold-frames, without probes (state Locked). */
	virtual bool keep_holding() const { return false; }

	/** Rounds after the first are kept within a probe budget below 1. */
	bool probes_limited() const { return budget_.limited() && decisions_ > 0; }

	/** A probe budget below 1 is set (probes_limited() once a round decided). */
	bool budget_limited() const { return budget_.limited(); }

	/**
	 * One frame held at the estimate against the decision's @p reference
	 * histogram and its entropy: true once rescan-frames held frames in a
	 * row were further than rescan-threshold (1 − BC) from it or poorer than
	 * (1 − rescan-entropy-drop) × @p reference_entropy (then the count
	 * starts again; a finished round starts it again too).
	 */
	bool held_frames_moved(const CellMeasure &m, const std::vector<double> &reference,
			       double reference_entropy);

	/** The best measured cell of @p round by entropy, or −1. */
	static int best_cell(const ProbeSchedule &round);

	SettingGrid grid_;
	ExposureSettings estimate_;
	double seed_ = 1.0;
	double rescan_threshold_ = 0.1;

private:
	enum class Mode { Round, Hold };

	ControllerOutput request(const ExposureSettings &s, bool probe, std::uint64_t frame,
				 ControllerState state);
	void begin_round(std::uint64_t frame);
	bool taken_at_estimate(const ExposureSettings &taken_with) const;

	WorkingImage working_;
	ProbeSchedule round_;
	std::vector<int> round_cells_; /**< next_round()'s, memory kept */
	RequestLog log_;
	CellMeasure last_measure_;
	ProbeBudget budget_;      /**< probe requests */
	ProbeBudget seen_probes_; /**< frames flagged probe, for ControllerOutput::probe_share */
	double probe_budget_ = 1.0;
	Mode mode_ = Mode::Round;
	bool configured_ = false;
	int held_ = 0;
	int off_frames_ = 0; /**< held frames in a row unlike the decision */
	int decisions_ = 0;
	std::uint64_t round_start_ = 0;
	int last_round_frames_ = 0;
	int last_round_cells_ = 0;
	std::uint64_t probe_frames_ = 0;
	ExposureSettings last_request_;
	bool last_probe_ = false;
	bool has_last_request_ = false;

	/* Tunables (see the parameter table). */
	double exposure_levels_ = 15.0;
	double focus_levels_ = 14.0;
	double working_width_ = 320.0;
	double bins_ = 256.0;
	double hold_frames_ = 5.0;
	double match_tolerance_ = 0.25;
	double budget_frames_ = kDefaultProbeBudgetFrames;
	double rescan_frames_ = 2.0;
	double rescan_entropy_drop_ = 0.2;
};

} /* namespace autoexposure */
