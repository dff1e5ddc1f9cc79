/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/gradient_ascent_controller.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>


#include "autoexposure/metrics/reference_kernels.h"
#include "autoexposure/metrics/soft_percentile.h"
#include "metrics/avx2.h"
#include "metrics/block_sums.h"
#include "vector_clones.h"

namespace autoexposure {

namespace {

/* J is tabulated at v = j / kTableSize, j = 0..kTableSize. */
constexpr int kTableSize = 4096;
/* Working pixels at or beyond these levels with G = 0 are saturated / black
 * (the shares' thresholds, WorkingImage). */
constexpr float kSaturatedLevel = 0.98f;
constexpr float kBlackLevel = 0.02f;
/* Means below this are black: step up by the cap. */
constexpr double kBlackMean = 1e-6;
constexpr double kFallbackMean = 0.5;
/* Exposure values closer than this (log ratio) count as the same setting. */
constexpr double kSameSettings = 1e-3;
/* Tracking steps below this (log ratio, 1 %) are not taken: converged. */
constexpr double kMinLogStep = 0.01;
/* A frame within this |ln| of a probe was taken with it. */
constexpr double kProbeTolerance = 0.01;

/*
 * One row of Sobel / 4 (borders replicated) from the rows above, at and
 * below it: cv::Sobel's values to the bit. It runs a row pass, then a column
 * pass, with the 1/4 on the smoothing kernel ([¼ ½ ¼]); a scale by a power of
 * two rounds alike wherever it is applied, so the passes can be fused here.
 * cv::Sobel builds a filter engine (heap blocks) on every call.
 */
inline __attribute__((always_inline)) void sobel_at(const float *up, const float *mid,
						     const float *dn, int l, int x, int r, float *gx,
						     float *gy)
{
	const float d_up = up[r] - up[l], d_mid = mid[r] - mid[l], d_dn = dn[r] - dn[l];
	gx[x] = 0.25f * ((d_up + d_dn) + 2.0f * d_mid);
	const float s_up = 0.25f * ((up[l] + up[r]) + 2.0f * up[x]);
	const float s_dn = 0.25f * ((dn[l] + dn[r]) + 2.0f * dn[x]);
	gy[x] = s_dn - s_up;
}

AE_VECTOR_CLONES
void sobel_row(const float *up, const float *mid, const float *dn, int w, float *__restrict__ gx,
	       float *__restrict__ gy)
{
	sobel_at(up, mid, dn, 0, 0, std::min(1, w - 1), gx, gy);
	for (int x = 1; x < w - 1; x++)
		sobel_at(up, mid, dn, x - 1, x, x + 1, gx, gy);
	if (w > 1)
		sobel_at(up, mid, dn, w - 2, w - 1, w - 1, gx, gy);
}

/* Sobel / 4 of @p src into @p dx, @p dy (borders replicated), as cv::Sobel. */
void gradients(const cv::Mat &src, cv::Mat *dx, cv::Mat *dy)
{
	if (reference_kernels()) {
		cv::Sobel(src, *dx, CV_32F, 1, 0, 3, 0.25, 0.0, cv::BORDER_REPLICATE);
		cv::Sobel(src, *dy, CV_32F, 0, 1, 3, 0.25, 0.0, cv::BORDER_REPLICATE);
		return;
	}
	const int w = src.cols, h = src.rows;
	dx->create(h, w, CV_32FC1);
	dy->create(h, w, CV_32FC1);
	for (int y = 0; y < h; y++)
		sobel_row(src.ptr<float>(std::max(y - 1, 0)), src.ptr<float>(y),
			  src.ptr<float>(std::min(y + 1, h - 1)), w, dx->ptr<float>(y),
			  dy->ptr<float>(y));
}

/* G = gx² + gy² of the contiguous float images, row by row, into @p g. */
void squared_magnitude(const cv::Mat &gx, const cv::Mat &gy, std::vector<float> *g)
{
	const int w = gx.cols, h = gx.rows;
	g->resize(static_cast<std::size_t>(w) * h);
	for (int y = 0; y < h; y++) {
		const float *a = gx.ptr<float>(y);
		const float *b = gy.ptr<float>(y);
		float *o = g->data() + static_cast<std::size_t>(y) * w;
		for (int x = 0; x < w; x++)
			o[x] = a[x] * a[x] + b[x] * b[x];
	}
}

/* The counting loops want the vectoriser (see vector_clones.h): about 60 µs
 * for a 1280×800 GRAY8 frame instead of 480 µs. */
#if defined(__GNUC__) && !defined(__clang__)
#define AE_VECTORISE AE_VECTOR_CLONES __attribute__((optimize("tree-vectorize", "vect-cost-model=dynamic")))
#else
#define AE_VECTORISE AE_VECTOR_CLONES
#endif

/* count[x] += (p[x] ≥ top) for one row. */
AE_VECTORISE
void count_top(const std::uint8_t *p, int n, std::uint8_t top, std::uint8_t *count)
{
	for (int x = 0; x < n; x++)
		count[x] = static_cast<std::uint8_t>(count[x] + (p[x] >= top));
}

AE_VECTORISE
void count_top(const std::uint16_t *p, int n, std::uint16_t top, std::uint8_t *count)
{
	for (int x = 0; x < n; x++)
		count[x] = static_cast<std::uint8_t>(count[x] + (p[x] >= top));
}

/*
 * J of a row of working levels @p l whose blocks have a share @p c of
 * clipped samples (nullptr: none): (1 − c) J(L_u), L_u = (L − c) / (1 − c),
 * without a branch. The same values as j_row_reference(): with c = 0 the
 * division and the product are by 1; a wholly clipped block (1 − c = 0,
 * else at least 1/f²) divides by a tiny floor instead of 0, where L − 1 ≤ 0
 * clamps to 0 as there, and 0 · J(0) is the same. GCC 12 does not vectorise
 * the clamp, the conversion and the look-up together: AVX2 intrinsics do,
 * the scalar loop takes the rest (and other machines).
 */
inline __attribute__((always_inline)) float j_at(float l, float c, const float *table)
{
	const float open = 1.0f - c;
	const float u = (l - c) / std::max(open, 1e-30f);
	const float v = std::min(std::max(u, 0.0f), 1.0f);
	return open * table[static_cast<int>(v * kTableSize + 0.5f)];
}

#ifdef AE_AVX2_KERNELS
AE_AVX2 int j_row_avx2(const float *l, const float *c, int n,
						 const float *table, float *o)
{
	const __m256 one = _mm256_set1_ps(1.0f), zero = _mm256_setzero_ps();
	const __m256 tiny = _mm256_set1_ps(1e-30f), half = _mm256_set1_ps(0.5f);
	const __m256 size = _mm256_set1_ps(static_cast<float>(kTableSize));
	int x = 0;
	for (; x + 8 <= n; x += 8) {
		const __m256 lv = _mm256_loadu_ps(l + x);
		const __m256 cv = c ? _mm256_loadu_ps(c + x) : zero;
		const __m256 open = _mm256_sub_ps(one, cv);
		const __m256 u = _mm256_div_ps(_mm256_sub_ps(lv, cv), _mm256_max_ps(open, tiny));
		const __m256 v = _mm256_min_ps(_mm256_max_ps(u, zero), one);
		const __m256i i = _mm256_cvttps_epi32(_mm256_add_ps(_mm256_mul_ps(v, size), half));
		_mm256_storeu_ps(o + x, _mm256_mul_ps(open, _mm256_i32gather_ps(table, i, 4)));
	}
	return x;
}
#endif

void j_row(const float *l, const float *c, int n, const float *table, float *o)
{
	int x = 0;
#ifdef AE_AVX2_KERNELS
	if (cpu_has_avx2())
		x = j_row_avx2(l, c, n, table, o);
#endif
	for (; x < n; x++)
		o[x] = j_at(l[x], c ? c[x] : 0.0f, table);
}

/* The scalar reference of j_row() with clipped shares (reference_kernels()). */
void j_row_reference(const float *l, const float *c, int n, const float *table, float *o)
{
	for (int x = 0; x < n; x++) {
		if (c[x] == 0.0f) {
			const float v = std::clamp(l[x], 0.0f, 1.0f);
			o[x] = table[static_cast<int>(v * kTableSize + 0.5f)];
			continue;
		}
		const float open = 1.0f - c[x];
		const float v = open > 0.0f ? std::clamp((l[x] - c[x]) / open, 0.0f, 1.0f) : 0.0f;
		o[x] = open * table[static_cast<int>(v * kTableSize + 0.5f)];
	}
}

/*
 * Σ W G and Σ W · 2 (∇L · ∇J) of one row in eight running sums each, so
 * that the loop vectorises (the reference adds pixel after pixel: the sums
 * round differently, by a few float ulps of the row's sum); the saturated
 * and black weights are left to saturated_weights(), run only when the
 * saturation term is on.
 */
AE_VECTORISE
void moments_row(const float *gg, const float *ww, const float *ax, const float *ay,
		 const float *bx, const float *by, int n, double *rm, double *rd)
{
	float am[8] = {}, ad[8] = {};
	int x = 0;
	for (; x + 8 <= n; x += 8)
		for (int j = 0; j < 8; j++) {
			am[j] += ww[x + j] * gg[x + j];
			ad[j] += ww[x + j] * 2.0f * (ax[x + j] * bx[x + j] + ay[x + j] * by[x + j]);
		}
	double m = 0.0, d = 0.0;
	for (int j = 0; j < 8; j++) {
		m += am[j];
		d += ad[j];
	}
	for (; x < n; x++) {
		m += ww[x] * gg[x];
		d += ww[x] * 2.0f * (ax[x] * bx[x] + ay[x] * by[x]);
	}
	*rm = m;
	*rd = d;
}

/* The reference: a float sum each, pixel after pixel. */
void moments_row_reference(const float *gg, const float *ww, const float *ax, const float *ay,
			   const float *bx, const float *by, int n, double *rm, double *rd)
{
	float m = 0.0f, d = 0.0f;
	for (int x = 0; x < n; x++) {
		m += ww[x] * gg[x];
		d += ww[x] * 2.0f * (ax[x] * bx[x] + ay[x] * by[x]);
	}
	*rm = m;
	*rd = d;
}

/* The weights of the saturated and black pixels with G = 0, summed into @p over and @p under. */
void saturated_weights(const float *l, const float *gg, const float *ww, int n, double *over,
		       double *under)
{
	for (int x = 0; x < n; x++) {
		if (gg[x] == 0.0f) {
			if (l[x] >= kSaturatedLevel)
				*over += ww[x];
			else if (l[x] <= kBlackLevel)
				*under += ww[x];
		}
	}
}

/*
 * The shares of one working row from the top-code counts of its blocks'
 * columns: sums of @p factor adjacent counts (exact integers) times @p scale.
 */
AE_VECTORISE
void shares_row(const std::uint8_t *count, int cols, int factor, float scale, float *o)
{
	if (block_sums(count, cols, factor, scale, o))
		return;
	for (int x = 0; x < cols; x++) {
		unsigned s = 0;
		for (int j = 0; j < factor; j++)
			s += count[static_cast<std::size_t>(x) * factor + j];
		o[x] = static_cast<float>(s) * scale;
	}
}

/*
 * Per working pixel, the share of its factor × factor source samples at the
 * top code (clipped) into @p share (rows × cols, CV_32FC1): the blocks
 * make_working_image() averages. Factors above 255 are not counted (false).
 */
bool clipped_shares(const ImageView &image, int factor, int rows, int cols, cv::Mat *share)
{
	if (factor > 255)
		return false;
	share->create(rows, cols, CV_32FC1);
	const int n = cols * factor;
	const int top = image.luma_max();
	const bool aligned16 = image.format == PixelFormat::Gray16 && image.stride_bytes % 2 == 0 &&
			       reinterpret_cast<std::uintptr_t>(image.data) % 2 == 0;
	thread_local std::vector<std::uint16_t> row;
	thread_local std::vector<std::uint8_t> count;
	row.resize(static_cast<std::size_t>(image.luma_width()));
	count.resize(static_cast<std::size_t>(n));
	const float scale = 1.0f / static_cast<float>(factor * factor);
	for (int oy = 0; oy < rows; oy++) {
		std::fill(count.begin(), count.end(), std::uint8_t{0});
		for (int k = 0; k < factor; k++) {
			const int y = oy * factor + k;
			if (image.format == PixelFormat::Gray8) {
				count_top(image.row(y), n, static_cast<std::uint8_t>(top), count.data());
			} else if (aligned16) {
				/* Samples above the bit depth count as the top code too. */
				count_top(reinterpret_cast<const std::uint16_t *>(image.row(y)), n,
					  static_cast<std::uint16_t>(top), count.data());
			} else {
				image.luma_row(y, row.data());
				count_top(row.data(), n, static_cast<std::uint16_t>(top), count.data());
			}
		}
		/* Clipping is local: most block rows have no sample at the top code. */
		std::uint8_t any = 0;
		for (std::size_t i = 0; i < count.size(); i++)
			any |= count[i];
		if (any == 0)
			std::fill_n(share->ptr<float>(oy), cols, 0.0f);
		else
			shares_row(count.data(), cols, factor, scale, share->ptr<float>(oy));
	}
	return true;
}

} /* namespace */

GradientAscentController::GradientAscentController()
{
	parameters_.add({"p", 0.0, 1.0, 0.7,
			 "percentile p of the soft-percentile weights (authors' code 0.7; thesis 0.00001)"},
			&p_);
	parameters_.add({"k", 0.1, 50.0, 5.0,
			 "sharpness k of the soft-percentile weights (authors' code 5; thesis 7)"},
			&k_);
	parameters_.add({"step", 0.001, 10.0, 0.8,
			 "gradient-ascent step γ: ln Δt' = ln Δt + γ ∂ln M/∂ln Δt (thesis γ 0.8, "
			 "here on the scale-free log update)"},
			&step_);
	parameters_.add({"max-step", 1.001, 64.0, 1.1,
			 "largest change of exposure value per decision of the update, as a ratio "
			 "(authors: ±10 %)"},
			&max_step_);
	parameters_.add({"search-max-step", 1.001, 64.0, 8.0,
			 "largest change per decision during the fast-start search and the "
			 "clipped/dark/flat fallbacks, as a ratio"},
			&search_max_step_);
	parameters_.add({"working-width", 0.0, 8192.0, 320.0,
			 "largest luma width the metric runs at, after area downsampling by a whole "
			 "factor (0: full size)"},
			&working_width_);
	parameters_.add_switch("clipped-samples", true,
			"on: J of a working pixel is (1 − c) J(L_u), c its share of full-resolution "
			"samples at the top code, L_u the mean of the others (clipped samples do not "
			"respond); off: J(L) of the working level alone",
			&clipped_samples_);
	parameters_.add({"saturation-term", 0.0, 100.0, 0.0,
			 "the thesis' ∓2 for saturated/black pixels with G = 0, in units of M (0: off; "
			 "it biases ∂M/∂Δt negative on mostly clipped frames, whose M peak it misses)"},
			&saturation_term_);
	parameters_.add({"converged-band", 0.0, 10.0, 0.3,
			 "|∂ln M/∂ln Δt| up to which the exposure is held and counts as converged"},
			&converged_band_);
	parameters_.add({"min-metric", 0.0, 1.0, 1e-6,
			 "M (squared gradient, full-range edge = 1) below which the frame is flat and "
			 "a brightness step towards mid-grey replaces the gradient"},
			&min_metric_);
	parameters_.add_switch("fast-start", true,
			"on: at start and after a fallback, search: steps of at least max-step up to "
			"search-max-step, doubling while the sign stays, bisecting the bracket of "
			"exposures seen too dark and too bright, until it is narrow or converged",
			&fast_start_);
	parameters_.add_switch("search-secant", true,
			"on: once the search has seen the slope positive at one exposure and negative "
			"at another, it steps to the secant's zero of the slope (in ln exposure) "
			"between them; off: it halves the bracket",
			&search_secant_);
	parameters_.add({"saturated-share", 0.0, 1.0, 0.9,
			 "full-resolution share of clipped samples above which the frame steps down "
			 "by search-max-step"},
			&saturated_share_);
	parameters_.add({"dark-share", 0.0, 1.0, 0.5,
			 "full-resolution share of black samples above which a frame whose derivative "
			 "is positive steps up by search-max-step"},
			&dark_share_);
	parameters_.add({"bins", 0.0, 65536.0, 4096.0,
			 "histogram bins of the gradient ranking (0: exact sort, slow)"},
			&bins_);
	GlobalSweep::Options global;
	global.description =
		"on: the first frame starts a pipelined sweep of measured M (one new exposure "
		"value per frame, global-ratio apart, a side stopping after global-falls falls of M "
		"in a row) and the "
		"search starts at its estimate, stepping at most by global-ratio (not in the "
		"paper)";
	global.dark_share = &dark_share_;
	global.saturated_share = &saturated_share_;
	global_.add_parameters(&parameters_, global);
	build_table();
}

void GradientAscentController::set_response(const CameraResponse &response)
{
	response_ = response;
	build_table();
}

void GradientAscentController::build_table()
{
	j_table_.resize(kTableSize + 1);
	for (int j = 0; j <= kTableSize; j++) {
		const double v = static_cast<double>(j) / kTableSize;
		j_table_[j] = static_cast<float>(1.0 / response_.g_prime(v));
	}
}

double GradientAscentController::metric(const cv::Mat &luma01, double p, double k)
{
	if (luma01.empty() || luma01.type() != CV_32FC1)
		return 0.0;
	/* Kept per thread: no allocation per frame. */
	thread_local cv::Mat gx, gy;
	thread_local std::vector<float> g;
	gradients(luma01, &gx, &gy);
	squared_magnitude(gx, gy, &g);
	return soft_percentile(g, p, k, 4096);
}

GradientAscentController::Analysis GradientAscentController::analyse(const cv::Mat &luma01)
{
	if (luma01.empty() || luma01.type() != CV_32FC1)
		return Analysis{};

	/* J = Δt ∂I/∂Δt = 1/g′(I). */
	const int w = luma01.cols, h = luma01.rows;
	jimg_.create(h, w, CV_32FC1);
	const float *table = j_table_.data();
	for (int y = 0; y < h; y++)
		j_row(luma01.ptr<float>(y), nullptr, w, table, jimg_.ptr<float>(y));
	return analyse_with_j(luma01);
}

GradientAscentController::Analysis GradientAscentController::analyse(const WorkingImage &working,
								     const ImageView &source)
{
	const cv::Mat &luma01 = working.luma;
	if (luma01.empty() || luma01.type() != CV_32FC1)
		return Analysis{};
	const int w = luma01.cols, h = luma01.rows;
	const int factor = working.source_width / w;
	/* No sample at 98 % of range or more: none at the top code either. */
	if (!clipped_samples_ || working.saturated_fraction <= 0.0 || !source.valid() ||
	    factor < 1 || source.luma_width() != working.source_width ||
	    source.luma_height() != working.source_height || working.source_height / factor != h)
		return analyse(luma01);

	/* A block with a share c of clipped samples: those do not respond, the
	 * others (mean L_u = (L − c)/(1 − c)) respond by J(L_u) each. */
	if (!clipped_shares(source, factor, h, w, &clipped_))
		return analyse(luma01);
	jimg_.create(h, w, CV_32FC1);
	const float *table = j_table_.data();
	const bool reference = reference_kernels();
	for (int y = 0; y < h; y++) {
		const float *l = luma01.ptr<float>(y), *c = clipped_.ptr<float>(y);
		if (reference)
			j_row_reference(l, c, w, table, jimg_.ptr<float>(y));
		else
			j_row(l, c, w, table, jimg_.ptr<float>(y));
	}
	return analyse_with_j(luma01);
}

GradientAscentController::Analysis GradientAscentController::analyse_with_j(const cv::Mat &luma01)
{
	Analysis a;
	const int w = luma01.cols, h = luma01.rows;
	gradients(luma01, &gx_, &gy_);
	squared_magnitude(gx_, gy_, &g_);
	soft_percentile_value_weights(g_, p_, k_, static_cast<int>(bins_), &w_);
	/* ∇J row by row into one row each (it is only summed), or, for the
	 * reference, whole images. */
	const bool reference = reference_kernels();
	if (reference) {
		gradients(jimg_, &jx_, &jy_);
	} else {
		jx_.create(1, w, CV_32FC1);
		jy_.create(1, w, CV_32FC1);
	}

	/* The saturated and black weights only count with the saturation term
	 * on: off (the default), D is Σ W · 2 (∇L · ∇J) alone. */
	const bool saturation = saturation_term_ != 0.0 || reference;
	double m = 0.0, d = 0.0, w_over = 0.0, w_under = 0.0;
	for (int y = 0; y < h; y++) {
		const float *ax = gx_.ptr<float>(y), *ay = gy_.ptr<float>(y);
		const float *bx, *by;
		if (reference) {
			bx = jx_.ptr<float>(y);
			by = jy_.ptr<float>(y);
		} else {
			sobel_row(jimg_.ptr<float>(std::max(y - 1, 0)), jimg_.ptr<float>(y),
				  jimg_.ptr<float>(std::min(y + 1, h - 1)), w, jx_.ptr<float>(0),
				  jy_.ptr<float>(0));
			bx = jx_.ptr<float>(0);
			by = jy_.ptr<float>(0);
		}
		const std::size_t row = static_cast<std::size_t>(y) * w;
		const float *gg = g_.data() + row, *ww = w_.data() + row;
		double rm, rd;
		(reference ? moments_row_reference : moments_row)(gg, ww, ax, ay, bx, by, w, &rm, &rd);
		if (saturation)
			saturated_weights(luma01.ptr<float>(y), gg, ww, w, &w_over, &w_under);
		m += rm;
		d += rd;
	}
	a.metric = m;
	a.derivative = saturation ? d + saturation_term_ * m * (w_under - w_over) : d;
	a.slope = m > 0.0 ? a.derivative / m : 0.0;
	return a;
}

void GradientAscentController::configure(const ExposureLimits &limits,
					 const ExposureSettings &start)
{
	(void)start;
	allocator_ = ExposureAllocator(limits);
	decisions_.reset();
	last_ = Analysis{};
	have_previous_ = false;
	search_.start(fast_start_);
	global_.reset();
	awaiting_estimate_ = false;
	narrow_search_ = false;
}

ControllerOutput GradientAscentController::global_sweep_step(const FrameContext &frame,
							     double log_ev)
{
	ControllerOutput out;
	out.metric = last_.metric;
	out.state = ControllerState::Searching;
	global_.observe(&sweep_, {log_ev, last_.metric, working_.saturated_fraction,
				  working_.dark_fraction},
			kProbeTolerance);
	if (!sweep_.done()) {
		request_exposure_value(allocator_, frame.taken_with, std::exp(sweep_.next()), &out);
		return out;
	}
	/* Done: the probes still in flight lie beyond a fall. */
	request_exposure_value(allocator_, frame.taken_with, std::exp(sweep_.estimate()), &out);
	awaiting_estimate_ = true;
	estimate_log_ev_ = std::log(exposure_value_us(out.request));
	estimate_frame_ = frame.frame;
	estimate_out_ = out;
	have_previous_ = false;
	decisions_.reset();
	/* After a fine sweep the estimate is near the peak: the capped update
	 * alone tracks it. */
	search_.start(fast_start_ && !global_.refined());
	narrow_search_ = true;
	return out;
}

ControllerOutput GradientAscentController::process(const FrameContext &frame)
{
	ControllerOutput out;
	const ImageView region = metric_region(frame);
	if (!frame.image ||
	    !make_working_image(region, static_cast<int>(working_width_), &working_))
		return out;

	const double ev_us = exposure_value_us(frame.taken_with);

	/* The global sweep scores every frame with the probe it was taken with. */
	if ((global_.pending() || global_.running()) && ev_us > 0.0) {
		last_ = analyse(working_, region);
		if (global_.pending())
			global_.start(&sweep_,
				      {std::log(ev_us), last_.metric, working_.saturated_fraction,
				       working_.dark_fraction},
				      std::log(allocator_.min_exposure_value_us()),
				      std::log(allocator_.max_exposure_value_us()));
		return global_sweep_step(frame, std::log(ev_us));
	}
	if (awaiting_estimate_) {
		if (std::fabs(std::log(ev_us) - estimate_log_ev_) > kProbeTolerance &&
		    frame.frame >= estimate_frame_ && frame.frame - estimate_frame_ <= kMaxInFlightFrames) {
			out = estimate_out_;
			out.metric = metric(working_.luma, p_, k_);
			return out;
		}
		awaiting_estimate_ = false;
	}

	/* In flight: repeat the decision (see GammaController). */
	if (const ControllerOutput *repeated = decisions_.repeat(ev_us, frame.frame)) {
		out = *repeated;
		out.metric = metric(working_.luma, p_, k_);
		return out;
	}

	last_ = analyse(working_, region);
	out.metric = last_.metric;

	const double search_log_cap = std::log(narrow_search_ ? std::min(search_max_step_, global_.ratio())
							       : search_max_step_);
	const double update_log_cap = std::log(max_step_);
	double log_step = 0.0;
	bool fallback = true;
	out.state = ControllerState::Searching;
	if (working_.saturated_fraction > saturated_share_) {
		/* Counted at full resolution: the downsampled mean hides clipping. */
		log_step = -search_log_cap;
	} else if (last_.metric < min_metric_) {
		double mean = frame.meter.weight > 0.0 ? frame.meter.mean
						       : cv::mean(working_.luma)[0];
		log_step = mean <= kBlackMean ? search_log_cap : std::log(kFallbackMean / mean);
	} else if (working_.dark_fraction > dark_share_ && last_.derivative > 0.0) {
		log_step = search_log_cap;
	} else {
		fallback = false;
		if (std::fabs(last_.slope) <= converged_band_) {
			out.state = ControllerState::Converged;
			search_.stop();
		} else {
			log_step = step_ * last_.slope;
			/* Tracking across a sign change of the slope: the secant's
			 * zero between the two exposures (regula falsi) instead of
			 * γ·slope, which overshoots a sharp peak into a ±cap cycle. */
			const double x = std::log(ev_us);
			if (!search_.active() && have_previous_ && previous_slope_ * last_.slope < 0.0 &&
			    std::fabs(x - previous_log_ev_) > kSameSettings)
				log_step = -last_.slope * (x - previous_log_ev_) /
					   (last_.slope - previous_slope_);
			if (!search_.active()) {
				log_step = std::clamp(log_step, -update_log_cap, update_log_cap);
				if (std::fabs(log_step) < kMinLogStep) {
					log_step = 0.0;
					out.state = ControllerState::Converged;
				}
			}
		}
		previous_log_ev_ = std::log(ev_us);
		previous_slope_ = last_.slope;
		have_previous_ = true;
	}
	if (fallback) {
		have_previous_ = false;
		narrow_search_ = false;
	}
	if (fallback && !search_.active())
		search_.start(fast_start_);
	log_step = std::clamp(log_step, -search_log_cap, search_log_cap);
	if (search_.active() && log_step != 0.0)
		log_step = search_.step(ev_us, log_step > 0.0 ? 1.0 : -1.0, log_step,
					search_log_cap, std::log(max_step_),
					fallback || !search_secant_ ? 0.0 : last_.slope);
	if (!search_.active() && !fallback)
		log_step = std::clamp(log_step, -update_log_cap, update_log_cap);

	request_exposure_value(allocator_, frame.taken_with, ev_us * std::exp(log_step), &out);
	decisions_.record(out, ev_us, frame.frame);
	return out;
}

} /* namespace autoexposure */
