/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "autoexposure/image_view.h"

namespace autoexposure {

/**
 * The inverse camera response g(I) = ln f⁻¹(I) (thesis §3.1.2, eq. 3.9–3.13;
 * ALGORITHMS.md §5): for a code value I in [0,1] (luma / its maximum),
 * g(I) = ln(E·Δt) + const, the log of the relative exposure that produced
 * I. Only differences of g carry meaning: its absolute offset is arbitrary.
 * Zhang 2017's derivative needs g′: ∂I/∂Δt = 1 / (g′(I) Δt).
 *
 * Stored as a table of samples (I_j, g_j), I_j strictly ascending inside
 * [0,1], g_j strictly increasing. Between samples g is interpolated
 * linearly. g′ is tabulated at the samples by central differences (one-sided
 * at the two ends) and interpolated linearly between them, so a curve read
 * back from a file has exactly the g′ of the curve written.
 *
 * Valid range: [valid_min(), valid_max()] = [I_0, I_{N−1}]. Outside it (codes
 * the curve does not know: below the first sample, where ln f⁻¹ runs to −∞
 * for every real camera, and above the last, where the sensor clips) g′ is
 * clamped to its value at the nearest end and g continues as the straight
 * line of that slope, so g and g′ are finite and g′ > 0 for every input,
 * including I = 0, I = 1 and codes outside [0,1]. NaN gives NaN.
 *
 * Built-ins match the simulator's curves (src/sim/response_curve.cpp, same
 * names) with the physical offset g(1) = 0 (f⁻¹(1) = full scale):
 *   linear  g = ln I
 *   gamma   g = 2.2 ln I                        (code = v^(1/2.2))
 *   srgb    g = ln(I / 12.92)                for I ≤ 0.04045,
 *           g = 2.4 ln((I + 0.055) / 1.055)  above (IEC 61966-2-1)
 *   default the simulator's default: linear
 * Their samples are I_j = j / N, j = 1..N (ln 0 does not exist).
 *
 * Text file (docs/camera-response.md):
 *
 *     # autoexposure camera response v1
 *     # any further lines starting with '#' are comments; blank lines are skipped
 *     samples N
 *     I_0 g_0
 *     …
 *     I_{N−1} g_{N−1}
 *
 * The first line must be exactly the header. N ≥ kMinSamples, then exactly N
 * lines of two finite numbers, I ascending strictly inside [0,1], g strictly
 * increasing with slopes between neighbours within 1e-300..1e300 (so g′ is
 * finite and > 0).
 */
class CameraResponse
{
public:
	static constexpr const char *kFileHeader = "# autoexposure camera response v1";
	static constexpr int kMinSamples = 8;
	static constexpr int kMaxSamples = 1 << 20;
	/** Samples of the built-ins. */
	static constexpr int kBuiltinSamples = 1024;

	/** builtin:default (linear). */
	CameraResponse();

	static CameraResponse linear(int samples = kBuiltinSamples);
	/** g = gamma · ln I: the simulator's "gamma" is gamma = 2.2. */
	static CameraResponse gamma(double gamma = 2.2, int samples = kBuiltinSamples);
	static CameraResponse srgb(int samples = kBuiltinSamples);

	/**
	 * "linear", "gamma", "srgb" or "default", with or without a "builtin:"
	 * prefix. False (and a reason in *error) for any other name.
	 */
	static bool builtin(const std::string &name, CameraResponse *out,
			    std::string *error = nullptr);

	/** "builtin:NAME" (or a bare built-in name) or the path of a response file. */
	static bool open(const std::string &spec, CameraResponse *out,
			 std::string *error = nullptr);

	/**
	 * A curve from samples, checked as the loader checks a file (count,
	 * finite, I strictly ascending in [0,1], g strictly increasing).
	 */
	static bool from_samples(const std::vector<double> &codes,
				 const std::vector<double> &log_exposures,
				 CameraResponse *out, std::string *error = nullptr,
				 const std::string &name = "samples");

	/** Reads the text format. Errors name the file and line. */
	static bool load(const std::string &path, CameraResponse *out,
			 std::string *error = nullptr);
	/** As load(), from a stream; @p source names it in errors. */
	static bool parse(std::istream &in, const std::string &source,
			  CameraResponse *out, std::string *error = nullptr);

	/** Writes the text format (17 significant digits: reads back exactly). */
	bool save(const std::string &path, std::string *error = nullptr) const;
	void write(std::ostream &out, const std::string &comment = std::string()) const;

	/** g(I) = ln f⁻¹(I), finite for every finite I (see the class comment). */
	double g(double code) const;
	/** g′(I), finite and > 0 for every finite I. */
	double g_prime(double code) const;
	/** f⁻¹(I) = exp(g(I)): the relative exposure, same arbitrary scale. */
	double exposure(double code) const;

	/**
	 * g′ at the codes k / (size − 1), k = 0..size−1: a lookup table for
	 * integer luma (size = luma_max + 1).
	 */
	std::vector<float> g_prime_table(int size) const;

	double valid_min() const { return codes_.front(); }
	double valid_max() const { return codes_.back(); }
	int size() const { return static_cast<int>(codes_.size()); }
	const std::vector<double> &codes() const { return codes_; }
	const std::vector<double> &log_exposures() const { return g_; }

	/** "linear", "gamma", "srgb", the file path, "calibrated", … (for logs). */
	const std::string &name() const { return name_; }
	void set_name(const std::string &name) { name_ = name; }

	/** The same curve with g shifted so that g(@p code) = @p value. */
	CameraResponse anchored(double code, double value) const;

private:
	struct Uninitialised {};
	explicit CameraResponse(Uninitialised) {}
	static CameraResponse tabulate(int samples, const std::string &name,
				       double (*fn)(double, double), double param);
	void build_derivative();
	/** Index j with codes_[j] ≤ code < codes_[j+1], code inside the range. */
	int segment(double code) const;

	std::string name_;
	std::vector<double> codes_;
	std::vector<double> g_;
	std::vector<double> dg_; /**< g′ at the samples */
	bool uniform_ = false;   /**< codes_ equally spaced: O(1) lookup */
	double step_ = 0.0;
};

/**
 * Distance between two responses as the calibration test measures it: both
 * mapped to the exposure domain X = exp(g) on [@p lo, @p hi], each normalised
 * to [0,1] there (X' = (X − X(lo)) / (X(hi) − X(lo)), which removes the
 * arbitrary offset of g), and the largest |X'_a − X'_b| over @p points
 * equally spaced codes. A fraction of the range: 0.02 is 2 %.
 */
double response_distance(const CameraResponse &a, const CameraResponse &b,
			 double lo = 0.05, double hi = 0.95, int points = 1001);

/** One image of an exposure sweep of a static scene. */
struct SweepImage {
	cv::Mat luma;       /**< CV_32FC1 luma scaled to [0,1] */
	double exposure = 0.0; /**< relative exposure (µs, or µs · gain factor), > 0 */
};

/**
 * Luma of @p view as CV_32FC1 in [0,1] (divided by luma_max(): the real
 * maximum of its bit depth). Empty for an invalid view.
 */
cv::Mat luma_from_view(const ImageView &view);

struct CalibrationOptions {
	/** Degree of the polynomial g (thesis §3.1.2: tenth degree). 2..15. */
	int degree = 10;
	/**
	 * What g is a polynomial of. LogCode: of ln I, which follows the
	 * ln-like shape every g has towards black with a low degree (exactly,
	 * for linear and pure-gamma sensors). Code: of I itself, the thesis'
	 * literal choice; it needs a high degree near I = 0 and fails the
	 * monotonicity check more often (use it with equalise).
	 */
	enum class Basis { LogCode, Code };
	Basis basis = Basis::LogCode;
	/**
	 * Weigh every stretch of codes alike, however many samples it holds
	 * (samples weighted by mean bin count / their bin's count, capped to
	 * [1/10, 10]). Helps Basis::Code, not needed with LogCode.
	 */
	bool equalise = false;
	/** Pixel locations sampled from the sweep (spread over the image). */
	int pixels = 4000;
	/**
	 * Codes outside [clip_low, clip_high] count as clipped (under/over
	 * exposed) and are left out. The result's valid range is the span of the
	 * codes kept: the run of 64 code bins around the median code that each
	 * hold at least max(8, samples / 1600) samples (codes only a few pixels
	 * reach would let the polynomial swing there).
	 */
	double clip_low = 0.02;
	double clip_high = 0.98;
	/** Samples of the output table, equally spaced over the valid range. */
	int table_samples = CameraResponse::kBuiltinSamples;
	/** Offset: g(anchor) = ln(anchor), anchor clamped into the valid range. */
	double anchor = 0.5;
	/** The sweep must span at least this many stops (log2 of longest / shortest). */
	double min_span_stops = 2.0;
	/** Neighbouring exposures at most this many stops apart. */
	double max_step_stops = 2.5;
	/**
	 * Equal steps (all within 5 % of their mean) at most this many stops:
	 * with one exposure ratio r throughout, any wiggle of g periodic in g
	 * with period ln r fits the data as well as the truth, and a degree-10
	 * polynomial can follow such a wiggle once the period is long. Unequal
	 * steps (ae-calibrate alternates 1.25 and 0.75 of the mean) avoid it.
	 */
	double max_equal_step_stops = 1.4;
	/**
	 * The valid range (the span of well-sampled codes) must reach below
	 * coverage_low and above coverage_high: a sweep that stays dark (or
	 * bright) measures mostly noise floor (or clipping).
	 */
	double coverage_low = 0.2;
	double coverage_high = 0.8;
	/** Reweighting passes (residuals in code units, see calibrate_response). */
	int iterations = 3;
	std::uint32_t seed = 1;
};

struct CalibrationResult {
	CameraResponse response;
	/**
	 * Polynomial coefficients of g in Chebyshev T_0..T_degree of x ∈ [−1,1],
	 * x the basis variable (ln I or I) mapped from [domain_lo, domain_hi].
	 */
	std::vector<double> coefficients;
	double domain_lo = 0.0, domain_hi = 1.0; /**< codes */
	int pixels_used = 0;
	int samples_used = 0;
	/** Times the range was narrowed to where the fit rises, and refitted. */
	int refits = 0;
	/** RMS of the fit's residuals, in ln exposure and in code units. */
	double rms_log = 0.0;
	double rms_code = 0.0;
};

/**
 * Estimates g from an exposure sweep of a static, constantly lit scene
 * (thesis §3.1.2: exposure raised exponentially from the lowest value, the
 * pairs (exposure, grey value) fitted by a tenth-degree polynomial).
 *
 * Per pixel rather than one grey value per image (which, for a scene that is
 * not uniform, mixes many irradiances through the non-linear f): every
 * sampled pixel i, exposed at t_k, gives g(I_ik) = ln E_i + ln t_k with its
 * own unknown irradiance E_i (the equations of Debevec & Malik, SIGGRAPH
 * 1997, with a polynomial g instead of their smoothed table). g is a
 * polynomial of degree @c degree in ln I (or I, see Basis), in Chebyshev
 * form over the valid range. The E_i are eliminated exactly (weighted mean
 * per pixel), leaving a linear least-squares problem in the coefficients,
 * solved by QR. The first pass weighs every equation alike; later passes
 * count residuals in code units (Δg / g′) and weigh each by the inverse of
 * the residual variance in its code bin, so noisy stretches (the noise floor
 * of a gamma curve) count less. If the fitted g does not rise near an end of
 * the range, the range is narrowed to the rising run around the median code
 * and the fit repeated (at most 3 times; CalibrationResult::refits). The
 * result is tabulated over the valid range and anchored by
 * CalibrationOptions::anchor.
 *
 * Needs ≥ 3 images of one size with positive, distinct exposures (any
 * order), spanning ≥ min_span_stops with steps ≤ max_step_stops (equal
 * steps: ≤ max_equal_step_stops). False and a reason in *error when the
 * input is unusable, the usable codes do not reach from coverage_low to
 * coverage_high, or the fitted g does not rise around the median code.
 */
bool calibrate_response(const std::vector<SweepImage> &images,
			const CalibrationOptions &options, CalibrationResult *result,
			std::string *error = nullptr);

} /* namespace autoexposure */
