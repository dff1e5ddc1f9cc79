/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cmath>
#include <functional>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "autoexposure/image_view.h"
#include "autoexposure/sim/closed_loop.h"
#include "run_measure.h"

namespace autoexposure::bench {

/**
 * A straight line ρ = x cos θ + y sin θ (paper 000, eq. 10) in pixels with
 * pixel centres at whole numbers, the origin the centre of the top-left
 * pixel (cv::HoughLines' origin). θ ∈ [0, π), ρ signed. A ground-truth
 * line also keeps a point of its segment (the anchor), see lines_match().
 */
struct PolarLine {
	double rho_px = 0.0;
	double theta_rad = 0.0;
	int votes = 0; /**< accumulator votes; 0 for ground truth */
	double anchor_x_px = std::nan(""); /**< ground truth: its segment's midpoint */
	double anchor_y_px = std::nan("");

	bool has_anchor() const { return !std::isnan(anchor_x_px); }
};

/** Paper 000's evaluation settings (Section VI). */
struct LineDetectorOptions {
	double canny_low = 50.0;
	double canny_high = 200.0;
	double rho_step_px = 1.0;           /**< Δρ */
	double theta_step_deg = 1.15;       /**< Δθ */
	int vote_threshold = 100;           /**< a line needs at least this many votes */
	int peak_window = 5;                /**< a line is the maximum of its window × window cells */
};

/**
 * Canny edges, then a Standard Hough Transform with its own accumulator:
 * cv::HoughLines keeps any cell larger than its four neighbours, the paper
 * asks for the maximum of a 5×5 neighbourhood. The accumulator has
 * cv::HoughLines' layout — N_θ = ⌊π / Δθ⌋ + 1 angles from 0 (the last
 * dropped when it lies within Δθ/2 of π), N_ρ = round((2 (W + H) + 1) / Δρ)
 * distances centred on 0 — so its votes are the same. The window wraps
 * around θ = π with ρ mirrored, since (ρ, π) is the line (−ρ, 0): a
 * vertical line is found once, not at both ends of the θ range.
 * Buffers are kept for the next frame of the same size.
 */
class HoughLineDetector
{
public:
	explicit HoughLineDetector(const LineDetectorOptions &options = {});

	/** Lines in a GRAY8 frame, strongest first. */
	std::vector<PolarLine> detect(const ImageView &gray8);
	std::vector<PolarLine> detect(const cv::Mat &gray8);
	/** Lines in an edge map (CV_8UC1, non-zero = edge), strongest first. */
	std::vector<PolarLine> lines_from_edges(const cv::Mat &edges);

	/** The last accumulator: CV_32SC1, one row per angle, one column per ρ cell. */
	const cv::Mat &accumulator() const { return votes_; }
	/** θ of row @p row and ρ of column @p column of accumulator(). */
	double theta_of_row(int row) const;
	double rho_of_column(int column) const;

	const LineDetectorOptions &options() const { return options_; }

private:
	void prepare(int width, int height);

	LineDetectorOptions options_;
	double theta_step_rad_;
	int width_ = 0;
	int height_ = 0;
	int theta_bins_ = 0;
	int rho_bins_ = 0;
	std::vector<float> cos_, sin_; /**< per angle, divided by Δρ */
	cv::Mat edges_;
	cv::Mat votes_;
};

/**
 * The ground-truth line of a segment given in pixels with pixel centres at
 * whole numbers (sim::LineSegment's convention, the accumulator's),
 * anchored at its midpoint. A degenerate segment (both ends equal) gives
 * θ = 0 through its point.
 */
PolarLine polar_line_of_segment(double x0_px, double y0_px, double x1_px, double y1_px);

/**
 * Paper eq. 11: |ρ_a − ρ_b| ≤ Δρ and |θ_a − θ_b| ≤ Δθ, θ compared across
 * the wrap at 0 / π, where (ρ, θ) ≡ (−ρ, θ ± π). When one line is anchored
 * (ground truth), its ρ is taken at the other's θ through its anchor: the
 * detected θ is a multiple of Δθ, and a θ error δ moves ρ by d · sin δ, d
 * the distance from the foot of the normal to the segment — a segment far
 * from the origin's foot would otherwise never be correct (1 px at
 * d = 50 px for δ = Δθ) and the choice of origin would decide N_cor.
 */
bool lines_match(const PolarLine &a, const PolarLine &b, double rho_tolerance_px,
		 double theta_tolerance_rad);

struct LineCounts {
	int detected = 0; /**< N_det: every line found */
	int correct = 0;  /**< N_cor: lines found that match some ground-truth line */
};

/** N_det and N_cor of @p detected against @p truth within (Δρ, Δθ). */
LineCounts count_lines(const std::vector<PolarLine> &detected, const std::vector<PolarLine> &truth,
		       double rho_tolerance_px, double theta_tolerance_rad);

/**
 * Paper 000's Table I measure on a run: N_det and N_cor (HoughLineDetector
 * with the paper's settings, tolerances Δρ and Δθ) on every frame that is
 * not a probe (ControllerOutput::probe), averaged over those frames.
 */
class LineMeasure : public RunMeasure
{
public:
	/** The ground-truth lines of the frame being observed. */
	using TruthLines = std::function<std::vector<PolarLine>()>;

	explicit LineMeasure(TruthLines truth, const LineDetectorOptions &options = {});

	std::vector<Column> columns() const override;
	void begin_run(const RunInfo &info) override;
	void observe(const FrameContext &frame, const ControllerOutput &output) override;
	void fill(ResultTable *table) const override;

	/** Frames measured in the run, and the mean counts over them. */
	int measured_frames() const { return measured_; }
	double mean_detected() const;
	double mean_correct() const;
	/** Thread CPU time of the detection and matching on each frame measured, µs. */
	const std::vector<double> &cpu_us() const { return cpu_us_; }

private:
	TruthLines truth_;
	HoughLineDetector detector_;
	int measured_ = 0;
	long detected_sum_ = 0;
	long correct_sum_ = 0;
	std::vector<double> cpu_us_;
};

} /* namespace autoexposure::bench */
