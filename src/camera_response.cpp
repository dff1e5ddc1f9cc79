/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/camera_response.h"
#include "file_kind.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <locale>
#include <numeric>
#include <random>
#include <sstream>

#include <opencv2/core.hpp>

namespace autoexposure {

namespace {

void set_error(std::string *error, const std::string &message)
{
	if (error)
		*error = message;
}

std::string format_double(double v)
{
	std::ostringstream s;
	s.imbue(std::locale::classic());
	s.precision(17);
	s << v;
	return s.str();
}

std::string short_double(double v)
{
	std::ostringstream s;
	s.imbue(std::locale::classic());
	s.precision(6);
	s << v;
	return s.str();
}

/* Splits on blanks and tabs. */
std::vector<std::string> tokens(const std::string &line)
{
	std::vector<std::string> out;
	std::size_t i = 0;
	while (i < line.size()) {
		while (i < line.size() && (line[i] == ' ' || line[i] == '\t'))
			i++;
		std::size_t j = i;
		while (j < line.size() && line[j] != ' ' && line[j] != '\t')
			j++;
		if (j > i)
			out.push_back(line.substr(i, j - i));
		i = j;
	}
	return out;
}

/* A whole token as a double, locale-independent; accepts "inf" and "nan". */
bool to_double(const std::string &token, double *v)
{
	const char *begin = token.data();
	const char *end = begin + token.size();
	if (begin != end && *begin == '+')
		begin++;
	auto r = std::from_chars(begin, end, *v);
	return r.ec == std::errc() && r.ptr == end;
}

/*
 * Checks samples as both from_samples() and the loader need. Returns -1 when
 * they are fine, else the index of the offending sample (or -2 for a count
 * problem) with the reason in *why.
 */
int check_samples(const std::vector<double> &codes, const std::vector<double> &g,
		  std::string *why)
{
	if (codes.size() != g.size()) {
		*why = "codes and log exposures differ in count (" +
		       std::to_string(codes.size()) + " vs " + std::to_string(g.size()) + ")";
		return -2;
	}
	const int n = static_cast<int>(codes.size());
	if (n < CameraResponse::kMinSamples) {
		*why = "too few samples: " + std::to_string(n) + " (at least " +
		       std::to_string(CameraResponse::kMinSamples) + ")";
		return -2;
	}
	if (n > CameraResponse::kMaxSamples) {
		*why = "too many samples: " + std::to_string(n) + " (at most " +
		       std::to_string(CameraResponse::kMaxSamples) + ")";
		return -2;
	}
	for (int j = 0; j < n; j++) {
		if (!std::isfinite(codes[j]) || !std::isfinite(g[j])) {
			*why = "non-finite value (I = " + short_double(codes[j]) +
			       ", g = " + short_double(g[j]) + ")";
			return j;
		}
		if (codes[j] < 0.0 || codes[j] > 1.0) {
			*why = "code I = " + short_double(codes[j]) + " outside [0, 1]";
			return j;
		}
		if (j > 0 && !(codes[j] > codes[j - 1])) {
			*why = "I not ascending: I = " + format_double(codes[j]) +
			       " after I = " + format_double(codes[j - 1]) +
			       " (codes must ascend strictly)";
			return j;
		}
		if (j > 0 && !(g[j] > g[j - 1])) {
			*why = "g not increasing: g(" + short_double(codes[j]) + ") = " +
			       format_double(g[j]) + " after g(" + short_double(codes[j - 1]) +
			       ") = " + format_double(g[j - 1]) +
			       " (a camera response must increase strictly)";
			return j;
		}
		/*
		 * g′ is built from these slopes (central differences are means of
		 * two): beyond 1e±300 it would overflow to infinity or vanish, and
		 * g′ must stay finite and > 0 for every code.
		 */
		const double slope = j > 0 ? (g[j] - g[j - 1]) / (codes[j] - codes[j - 1]) : 1.0;
		if (!(slope >= 1e-300 && slope <= 1e300)) {
			*why = "slope of g from I = " + format_double(codes[j - 1]) + " to I = " +
			       format_double(codes[j]) + " is " + short_double(slope) +
			       " (at most 1e300 and at least 1e-300, or g′ overflows or vanishes)";
			return j;
		}
	}
	return -1;
}

double g_gamma(double code, double gamma)
{
	return gamma * std::log(code);
}

/* The simulator's sRGB encode switches at v = 0.0031308, i.e. code 12.92 · that. */
double g_srgb(double code, double)
{
	if (code <= 12.92 * 0.0031308)
		return std::log(code / 12.92);
	return 2.4 * std::log((code + 0.055) / 1.055);
}

/* Chebyshev T_0..T_d at x and their derivatives dT/dx. */
void chebyshev(double x, int degree, double *t, double *dt)
{
	t[0] = 1.0;
	if (dt)
		dt[0] = 0.0;
	if (degree == 0)
		return;
	t[1] = x;
	if (dt)
		dt[1] = 1.0;
	for (int n = 2; n <= degree; n++) {
		t[n] = 2.0 * x * t[n - 1] - t[n - 2];
		if (dt)
			dt[n] = 2.0 * t[n - 1] + 2.0 * x * dt[n - 1] - dt[n - 2];
	}
}

/*
 * g as Σ c_n T_n(x), x the variable v mapped from [v(lo), v(hi)] to [−1,1],
 * where v = ln I (log_code) or v = I.
 */
struct Poly {
	std::vector<double> c; /* T_0..T_d */
	double lo = 0.0, hi = 1.0; /* codes */
	bool log_code = true;

	double v(double code) const { return log_code ? std::log(code) : code; }
	double x(double code) const
	{
		const double a = v(lo), b = v(hi);
		return (2.0 * v(code) - a - b) / (b - a);
	}
	/* dx/dcode */
	double dx(double code) const
	{
		const double scale = 2.0 / (v(hi) - v(lo));
		return log_code ? scale / code : scale;
	}
	double value(double code) const
	{
		const int d = static_cast<int>(c.size()) - 1;
		std::vector<double> t(d + 1);
		chebyshev(x(code), d, t.data(), nullptr);
		double s = 0.0;
		for (int n = 0; n <= d; n++)
			s += c[n] * t[n];
		return s;
	}
	double derivative(double code) const
	{
		const int d = static_cast<int>(c.size()) - 1;
		std::vector<double> t(d + 1), dt(d + 1);
		chebyshev(x(code), d, t.data(), dt.data());
		double s = 0.0;
		for (int n = 0; n <= d; n++)
			s += c[n] * dt[n];
		return s * dx(code);
	}
};

} /* namespace */

/* ---- CameraResponse ---------------------------------------------------- */

CameraResponse CameraResponse::tabulate(int samples, const std::string &name,
					 double (*fn)(double, double), double param)
{
	samples = std::max(CameraResponse::kMinSamples,
			   std::min(samples, CameraResponse::kMaxSamples));
	std::vector<double> codes(samples), g(samples);
	for (int j = 0; j < samples; j++) {
		codes[j] = static_cast<double>(j + 1) / samples;
		g[j] = fn(codes[j], param);
	}
	CameraResponse r{Uninitialised{}};
	std::string error;
	CameraResponse::from_samples(codes, g, &r, &error, name);
	return r;
}

CameraResponse::CameraResponse() : CameraResponse(linear())
{
}

CameraResponse CameraResponse::linear(int samples)
{
	return tabulate(samples, "linear", g_gamma, 1.0);
}

CameraResponse CameraResponse::gamma(double gamma, int samples)
{
	if (!(gamma > 0.0) || !std::isfinite(gamma))
		gamma = 2.2;
	return tabulate(samples, gamma == 2.2 ? "gamma" : "gamma " + short_double(gamma),
			g_gamma, gamma);
}

CameraResponse CameraResponse::srgb(int samples)
{
	return tabulate(samples, "srgb", g_srgb, 0.0);
}

bool CameraResponse::builtin(const std::string &spec, CameraResponse *out, std::string *error)
{
	std::string name = spec;
	if (name.rfind("builtin:", 0) == 0)
		name = name.substr(8);
	if (name == "linear" || name == "default") {
		*out = linear();
	} else if (name == "gamma") {
		*out = gamma();
	} else if (name == "srgb") {
		*out = srgb();
	} else {
		set_error(error, "unknown built-in camera response '" + spec +
					 "' (known: linear, gamma, srgb, default)");
		return false;
	}
	return true;
}

bool CameraResponse::open(const std::string &spec, CameraResponse *out, std::string *error)
{
	if (spec.rfind("builtin:", 0) == 0 || spec == "linear" || spec == "gamma" ||
	    spec == "srgb" || spec == "default" || spec.empty())
		return builtin(spec.empty() ? "default" : spec, out, error);
	return load(spec, out, error);
}

bool CameraResponse::from_samples(const std::vector<double> &codes,
				  const std::vector<double> &log_exposures,
				  CameraResponse *out, std::string *error,
				  const std::string &name)
{
	std::string why;
	int bad = check_samples(codes, log_exposures, &why);
	if (bad != -1) {
		if (bad >= 0)
			why = "sample " + std::to_string(bad) + ": " + why;
		set_error(error, name + ": " + why);
		return false;
	}
	CameraResponse r{Uninitialised{}};
	r.name_ = name;
	r.codes_ = codes;
	r.g_ = log_exposures;
	r.build_derivative();
	*out = std::move(r);
	return true;
}

void CameraResponse::build_derivative()
{
	const int n = size();
	step_ = (codes_.back() - codes_.front()) / (n - 1);
	uniform_ = true;
	for (int j = 0; j < n && uniform_; j++)
		uniform_ = std::fabs(codes_[j] - (codes_.front() + j * step_)) <= 1e-9 * step_;

	dg_.assign(n, 0.0);
	for (int j = 1; j + 1 < n; j++)
		dg_[j] = (g_[j + 1] - g_[j - 1]) / (codes_[j + 1] - codes_[j - 1]);
	/* Ends: second order one-sided where it stays positive, else first order. */
	auto end_slope = [&](int a, int b, int c) {
		const double h1 = codes_[b] - codes_[a], h2 = codes_[c] - codes_[a];
		const double d1 = (g_[b] - g_[a]) / h1;
		const double d2 = (g_[c] - g_[a]) / h2;
		/* Quadratic through the three points, slope at a. */
		const double s = (d1 * h2 - d2 * h1) / (h2 - h1);
		return s > 0.0 && std::isfinite(s) ? s : d1;
	};
	dg_[0] = end_slope(0, 1, 2);
	/* Mirrored: slope at the last sample from the two before it. */
	{
		const int a = n - 1, b = n - 2, c = n - 3;
		const double h1 = codes_[a] - codes_[b], h2 = codes_[a] - codes_[c];
		const double d1 = (g_[a] - g_[b]) / h1;
		const double d2 = (g_[a] - g_[c]) / h2;
		const double s = (d1 * h2 - d2 * h1) / (h2 - h1);
		dg_[a] = s > 0.0 && std::isfinite(s) ? s : d1;
	}
}

int CameraResponse::segment(double code) const
{
	const int n = size();
	int j;
	if (uniform_) {
		j = static_cast<int>((code - codes_.front()) / step_);
		j = std::max(0, std::min(j, n - 2));
		while (j > 0 && codes_[j] > code)
			j--;
		while (j < n - 2 && codes_[j + 1] <= code)
			j++;
	} else {
		auto it = std::upper_bound(codes_.begin(), codes_.end(), code);
		j = static_cast<int>(it - codes_.begin()) - 1;
		j = std::max(0, std::min(j, n - 2));
	}
	return j;
}

double CameraResponse::g(double code) const
{
	if (std::isnan(code))
		return code;
	if (code <= codes_.front())
		return g_.front() + dg_.front() * (code - codes_.front());
	if (code >= codes_.back())
		return g_.back() + dg_.back() * (code - codes_.back());
	const int j = segment(code);
	const double u = (code - codes_[j]) / (codes_[j + 1] - codes_[j]);
	return g_[j] + u * (g_[j + 1] - g_[j]);
}

double CameraResponse::g_prime(double code) const
{
	if (std::isnan(code))
		return code;
	if (code <= codes_.front())
		return dg_.front();
	if (code >= codes_.back())
		return dg_.back();
	const int j = segment(code);
	const double u = (code - codes_[j]) / (codes_[j + 1] - codes_[j]);
	return dg_[j] + u * (dg_[j + 1] - dg_[j]);
}

double CameraResponse::exposure(double code) const
{
	return std::exp(g(code));
}

std::vector<float> CameraResponse::g_prime_table(int size) const
{
	std::vector<float> t(std::max(size, 0));
	for (int k = 0; k < size; k++)
		t[k] = static_cast<float>(
			g_prime(size > 1 ? static_cast<double>(k) / (size - 1) : 0.0));
	return t;
}

CameraResponse CameraResponse::anchored(double code, double value) const
{
	CameraResponse r = *this;
	const double shift = value - g(code);
	for (double &v : r.g_)
		v += shift;
	return r;
}

bool CameraResponse::parse(std::istream &in, const std::string &source,
			   CameraResponse *out, std::string *error)
{
	std::string line;
	int line_no = 0;
	auto next_line = [&](bool skip_comments) {
		while (std::getline(in, line)) {
			line_no++;
			while (!line.empty() && (line.back() == '\r' || line.back() == ' ' ||
						 line.back() == '\t'))
				line.pop_back();
			if (!skip_comments)
				return true;
			std::size_t first = line.find_first_not_of(" \t");
			if (first == std::string::npos || line[first] == '#')
				continue;
			return true;
		}
		return false;
	};
	auto at = [&](int l) { return source + ":" + std::to_string(l) + ": "; };

	if (!next_line(false)) {
		set_error(error, source + ": empty file (expected first line '" +
					 std::string(kFileHeader) + "')");
		return false;
	}
	if (line != kFileHeader) {
		set_error(error, at(line_no) + "wrong header: expected '" +
					 std::string(kFileHeader) + "', got '" +
					 line.substr(0, 80) + "'");
		return false;
	}
	if (!next_line(true)) {
		set_error(error, source + ": no 'samples N' line");
		return false;
	}
	std::vector<std::string> tok = tokens(line);
	double declared = 0.0;
	if (tok.size() != 2 || tok[0] != "samples" || !to_double(tok[1], &declared) ||
	    declared != std::floor(declared)) {
		set_error(error, at(line_no) + "expected 'samples N', got '" +
					 line.substr(0, 80) + "'");
		return false;
	}
	if (declared < kMinSamples) {
		set_error(error, at(line_no) + "too few samples: " + tok[1] + " (at least " +
					 std::to_string(kMinSamples) + ")");
		return false;
	}
	if (declared > kMaxSamples) {
		set_error(error, at(line_no) + "too many samples: " + tok[1] + " (at most " +
					 std::to_string(kMaxSamples) + ")");
		return false;
	}
	const int n = static_cast<int>(declared);

	std::vector<double> codes, g;
	std::vector<int> lines;
	codes.reserve(n);
	g.reserve(n);
	while (next_line(true)) {
		if (static_cast<int>(codes.size()) == n) {
			set_error(error, at(line_no) + "more samples than the " +
						 std::to_string(n) + " declared");
			return false;
		}
		tok = tokens(line);
		double c = 0.0, v = 0.0;
		if (tok.size() != 2 || !to_double(tok[0], &c) || !to_double(tok[1], &v)) {
			set_error(error, at(line_no) + "expected two numbers 'I g(I)', got '" +
						 line.substr(0, 80) + "'");
			return false;
		}
		codes.push_back(c);
		g.push_back(v);
		lines.push_back(line_no);
	}
	if (static_cast<int>(codes.size()) < n) {
		set_error(error, source + ": too few samples: the file ends after " +
					 std::to_string(codes.size()) + " of the " +
					 std::to_string(n) + " declared");
		return false;
	}

	std::string why;
	int bad = check_samples(codes, g, &why);
	if (bad != -1) {
		set_error(error, (bad >= 0 ? at(lines[bad]) : source + ": ") + why);
		return false;
	}
	CameraResponse r{Uninitialised{}};
	r.name_ = source;
	r.codes_ = std::move(codes);
	r.g_ = std::move(g);
	r.build_derivative();
	*out = std::move(r);
	return true;
}

bool CameraResponse::load(const std::string &path, CameraResponse *out, std::string *error)
{
	/* A directory opens as an empty file, a FIFO blocks the open: say what it is. */
	const std::string kind = non_regular_kind(path);
	if (!kind.empty()) {
		set_error(error, path + ": is " + kind + ", not a camera response file");
		return false;
	}
	std::ifstream in(path, std::ios::binary);
	if (!in) {
		set_error(error, path + ": cannot open camera response file (" +
					 std::strerror(errno) + ")");
		return false;
	}
	return parse(in, path, out, error);
}

void CameraResponse::write(std::ostream &out, const std::string &comment) const
{
	std::ostringstream s;
	s.imbue(std::locale::classic());
	s.precision(17);
	s << kFileHeader << "\n";
	s << "# name: " << name_ << "\n";
	std::istringstream lines(comment);
	std::string line;
	while (std::getline(lines, line))
		s << "# " << line << "\n";
	s << "# columns: I (code, luma / max) and g(I) = ln f^-1(I) (offset arbitrary)\n";
	s << "samples " << size() << "\n";
	for (int j = 0; j < size(); j++)
		s << codes_[j] << " " << g_[j] << "\n";
	out << s.str();
}

bool CameraResponse::save(const std::string &path, std::string *error) const
{
	std::ofstream out(path, std::ios::binary | std::ios::trunc);
	if (!out) {
		set_error(error, path + ": cannot write (" + std::strerror(errno) + ")");
		return false;
	}
	write(out);
	out.flush();
	if (!out) {
		set_error(error, path + ": write failed (" + std::strerror(errno) + ")");
		return false;
	}
	return true;
}

/* ---- comparison -------------------------------------------------------- */

double response_distance(const CameraResponse &a, const CameraResponse &b, double lo,
			 double hi, int points)
{
	points = std::max(points, 2);
	/* Work relative to each curve's g at hi: exp() stays in range. */
	const double ga_lo = a.g(lo) - a.g(hi), gb_lo = b.g(lo) - b.g(hi);
	const double xa_lo = std::exp(ga_lo), xb_lo = std::exp(gb_lo);
	double worst = 0.0;
	for (int k = 0; k < points; k++) {
		const double code = lo + (hi - lo) * k / (points - 1);
		const double xa = (std::exp(a.g(code) - a.g(hi)) - xa_lo) / (1.0 - xa_lo);
		const double xb = (std::exp(b.g(code) - b.g(hi)) - xb_lo) / (1.0 - xb_lo);
		worst = std::max(worst, std::fabs(xa - xb));
	}
	return worst;
}

/* ---- calibration ------------------------------------------------------- */

cv::Mat luma_from_view(const ImageView &view)
{
	if (!view.valid())
		return cv::Mat();
	const int w = view.luma_width(), h = view.luma_height();
	cv::Mat out(h, w, CV_32FC1);
	std::vector<std::uint16_t> row(w);
	const float scale = 1.0f / static_cast<float>(std::max(1, view.luma_max()));
	for (int y = 0; y < h; y++) {
		view.luma_row(y, row.data());
		float *dst = out.ptr<float>(y);
		for (int x = 0; x < w; x++)
			dst[x] = row[x] * scale;
	}
	return out;
}

namespace {

/* An unclipped sample of one pixel: its code and the ln exposure it had. */
struct Sample {
	double code, log_t;
};

/* Samples grouped by pixel: pixel p owns samples [begin[p], begin[p + 1]). */
struct PixelSamples {
	std::vector<Sample> samples;
	std::vector<int> begin{0};

	int pixels() const { return static_cast<int>(begin.size()) - 1; }
	/* Keeps the samples added since the last end_pixel() as one pixel when
	 * there are at least 2, else drops them. */
	void end_pixel()
	{
		if (samples.size() - static_cast<std::size_t>(begin.back()) < 2)
			samples.resize(static_cast<std::size_t>(begin.back()));
		else
			begin.push_back(static_cast<int>(samples.size()));
	}
};

/* What a sweep's exposures span, once checked. */
struct SweepSpan {
	std::vector<int> order; /* image indices by rising exposure */
	double stops = 0.0;     /* from the shortest to the longest */
	double widest = 0.0;    /* the widest step between neighbours */
};

bool check_options(int count, const CalibrationOptions &options, std::string *error)
{
	if (count < 3) {
		set_error(error, "an exposure sweep needs at least 3 images, got " +
					 std::to_string(count));
		return false;
	}
	if (options.degree < 2 || options.degree > 15) {
		set_error(error, "polynomial degree " + std::to_string(options.degree) +
					 " outside 2..15");
		return false;
	}
	if (!(options.clip_low >= 0.0 && options.clip_low < options.clip_high &&
	      options.clip_high <= 1.0)) {
		set_error(error, "clip limits must satisfy 0 <= low < high <= 1");
		return false;
	}
	if (options.pixels < 1 || options.table_samples < CameraResponse::kMinSamples ||
	    options.table_samples > CameraResponse::kMaxSamples) {
		set_error(error, "need pixels >= 1 and table samples in " +
					 std::to_string(CameraResponse::kMinSamples) + ".." +
					 std::to_string(CameraResponse::kMaxSamples));
		return false;
	}
	return true;
}

bool check_images(const std::vector<SweepImage> &images, std::string *error)
{
	const cv::Size size = images[0].luma.size();
	for (std::size_t k = 0; k < images.size(); k++) {
		const SweepImage &im = images[k];
		if (im.luma.empty() || im.luma.type() != CV_32FC1) {
			set_error(error, "image " + std::to_string(k) +
						 ": empty or not a CV_32FC1 luma image");
			return false;
		}
		if (im.luma.size() != size) {
			set_error(error, "image " + std::to_string(k) + " is " +
						 std::to_string(im.luma.cols) + "x" +
						 std::to_string(im.luma.rows) + ", image 0 is " +
						 std::to_string(size.width) + "x" +
						 std::to_string(size.height) +
						 " (a sweep needs one size)");
			return false;
		}
		if (!(im.exposure > 0.0) || !std::isfinite(im.exposure)) {
			set_error(error, "image " + std::to_string(k) + ": exposure " +
						 short_double(im.exposure) +
						 " is not a positive finite number");
			return false;
		}
	}
	return true;
}

/* The exposures in order, each different, spanning enough stops in steps that
 * are neither too wide nor all alike (one ratio leaves a periodic wiggle). */
bool check_exposures(const std::vector<SweepImage> &images, const CalibrationOptions &options,
		     SweepSpan *span, std::string *error)
{
	const int count = static_cast<int>(images.size());
	std::vector<int> &order = span->order;
	order.resize(count);
	std::iota(order.begin(), order.end(), 0);
	std::sort(order.begin(), order.end(),
		  [&](int a, int b) { return images[a].exposure < images[b].exposure; });
	for (int k = 1; k < count; k++) {
		const double a = images[order[k - 1]].exposure, b = images[order[k]].exposure;
		if (b - a <= 1e-9 * b) {
			set_error(error, "images " + std::to_string(order[k - 1]) + " and " +
						 std::to_string(order[k]) +
						 " have the same exposure " + short_double(a) +
						 " (each exposure must differ)");
			return false;
		}
	}

	span->widest = 0.0;
	for (int k = 1; k < count; k++)
		span->widest = std::max(span->widest, std::log2(images[order[k]].exposure /
								images[order[k - 1]].exposure));
	span->stops = std::log2(images[order[count - 1]].exposure / images[order[0]].exposure);
	const double stops = span->stops, widest = span->widest;
	if (stops < options.min_span_stops) {
		set_error(error, "the sweep spans only " + short_double(stops) +
					 " stops (at least " +
					 short_double(options.min_span_stops) + " needed)");
		return false;
	}
	if (widest > options.max_step_stops) {
		set_error(error, "exposures up to " + short_double(widest) +
					 " stops apart (at most " +
					 short_double(options.max_step_stops) +
					 "): pixels need several unclipped codes each; "
					 "use more exposures");
		return false;
	}
	const double mean_step = stops / (count - 1);
	bool equal = true;
	for (int k = 1; k < count && equal; k++)
		equal = std::fabs(std::log2(images[order[k]].exposure /
					    images[order[k - 1]].exposure) -
				  mean_step) <= 0.05 * mean_step;
	if (equal && mean_step > options.max_equal_step_stops) {
		set_error(error, "all exposures are " + short_double(mean_step) +
					 " stops apart: with one ratio throughout, g is only "
					 "determined up to a wiggle with that period; use "
					 "steps of at most " +
					 short_double(options.max_equal_step_stops) +
					 " stops, or unequal steps");
		return false;
	}
	return true;
}

/* Pixel locations: one random pixel per cell of a grid over the image. */
std::vector<cv::Point> sample_locations(const cv::Size &size, const CalibrationOptions &options)
{
	const long total = static_cast<long>(size.width) * size.height;
	std::vector<cv::Point> where;
	if (options.pixels >= total) {
		for (int y = 0; y < size.height; y++)
			for (int x = 0; x < size.width; x++)
				where.emplace_back(x, y);
		return where;
	}
	std::mt19937 rng(options.seed);
	const double cell = std::sqrt(static_cast<double>(total) / options.pixels);
	const int nx = std::max(1, static_cast<int>(std::ceil(size.width / cell)));
	const int ny = std::max(1, static_cast<int>(std::ceil(size.height / cell)));
	for (int cy = 0; cy < ny; cy++) {
		const int y0 = cy * size.height / ny, y1 = (cy + 1) * size.height / ny;
		for (int cx = 0; cx < nx; cx++) {
			const int x0 = cx * size.width / nx, x1 = (cx + 1) * size.width / nx;
			if (y1 <= y0 || x1 <= x0)
				continue;
			std::uniform_int_distribution<int> ux(x0, x1 - 1), uy(y0, y1 - 1);
			where.emplace_back(ux(rng), uy(rng));
		}
	}
	return where;
}

/* Each location's unclipped codes, at least 2 per pixel kept. */
PixelSamples unclipped_samples(const std::vector<SweepImage> &images, const SweepSpan &span,
			       const std::vector<cv::Point> &where,
			       const CalibrationOptions &options)
{
	PixelSamples raw;
	for (const cv::Point &p : where) {
		for (int k : span.order) {
			const double c = images[k].luma.at<float>(p);
			if (!(c >= options.clip_low && c <= options.clip_high))
				continue;
			raw.samples.push_back({ c, std::log(images[k].exposure) });
		}
		raw.end_pixel();
	}
	return raw;
}

/*
 * The valid range: the run of well-filled code bins around the median code.
 * Codes only a few pixels reach (a lamp in a dark sweep) would leave the
 * polynomial free to swing there.
 */
void well_filled_range(const std::vector<Sample> &raw, const CalibrationOptions &options,
		       double *keep_lo, double *keep_hi)
{
	*keep_lo = options.clip_low;
	*keep_hi = options.clip_high;
	if (raw.empty())
		return;
	constexpr int kBins = 64;
	const double width = (options.clip_high - options.clip_low) / kBins;
	std::vector<int> hist(kBins, 0);
	auto bin_of = [&](double c) {
		return std::min(kBins - 1, std::max(0, static_cast<int>((c - options.clip_low) / width)));
	};
	for (const Sample &s : raw)
		hist[bin_of(s.code)]++;
	const int need = std::max(8, static_cast<int>(raw.size() / (kBins * 25)));
	int median_bin = 0;
	for (long acc = 0; median_bin < kBins; median_bin++) {
		acc += hist[median_bin];
		if (2 * acc >= static_cast<long>(raw.size()))
			break;
	}
	int b0 = median_bin, b1 = median_bin;
	while (b0 > 0 && hist[b0 - 1] >= need)
		b0--;
	while (b1 < kBins - 1 && hist[b1 + 1] >= need)
		b1++;
	if (b0 > 0)
		*keep_lo = options.clip_low + b0 * width;
	if (b1 < kBins - 1)
		*keep_hi = options.clip_low + (b1 + 1) * width;
}

/* The samples of @p raw within [keep_lo, keep_hi], the codes they span in *lo, *hi. */
PixelSamples samples_within(const PixelSamples &raw, double keep_lo, double keep_hi,
			    double *lo, double *hi)
{
	PixelSamples kept;
	*lo = 1.0;
	*hi = 0.0;
	for (int p = 0; p < raw.pixels(); p++) {
		for (int s = raw.begin[p]; s < raw.begin[p + 1]; s++)
			if (raw.samples[s].code >= keep_lo && raw.samples[s].code <= keep_hi)
				kept.samples.push_back(raw.samples[s]);
		const int first = kept.begin.back();
		kept.end_pixel();
		if (kept.begin.back() == first)
			continue;
		for (std::size_t s = static_cast<std::size_t>(first); s < kept.samples.size(); s++) {
			*lo = std::min(*lo, kept.samples[s].code);
			*hi = std::max(*hi, kept.samples[s].code);
		}
	}
	return kept;
}

/*
 * Density equalisation: a sweep of a real scene piles most samples into a
 * few codes (often the dark ones), and a polynomial fitted to that swings
 * where data are sparse. Each sample is weighted by (mean bin count / its
 * bin's count), capped to [1/10, 10], so every stretch of the code range
 * weighs about alike.
 */
std::vector<double> density_weights(const std::vector<Sample> &samples, double lo, double hi,
				    bool equalise)
{
	const int m = static_cast<int>(samples.size());
	std::vector<double> density(m, 1.0);
	if (!equalise)
		return density;
	constexpr int kBins = 32;
	constexpr double kCap = 10.0;
	std::vector<int> filled(kBins, 0);
	auto bin_of = [&](double code) {
		return std::min(kBins - 1, std::max(0, static_cast<int>((code - lo) / (hi - lo) * kBins)));
	};
	for (const Sample &s : samples)
		filled[bin_of(s.code)]++;
	const double mean = static_cast<double>(m) / kBins;
	for (int s = 0; s < m; s++) {
		const double f = mean / std::max(1, filled[bin_of(samples[s].code)]);
		density[s] = std::min(kCap, std::max(1.0 / kCap, f));
	}
	return density;
}

/*
 * The weights of a reweighting pass: residuals in code units (Δcode = Δg /
 * g′), each weighed by the inverse of its code bin's residual variance:
 * sensor noise differs along the curve, and near the noise floor the codes
 * are also biased.
 */
void reweigh(const Poly &poly, const PixelSamples &ps, const std::vector<double> &density,
	     double lo, double hi, std::vector<double> *weights)
{
	const std::vector<Sample> &samples = ps.samples;
	std::vector<double> &w = *weights;
	const int m = static_cast<int>(samples.size());
	std::vector<double> slope(m);
	for (int s = 0; s < m; s++)
		slope[s] = poly.derivative(samples[s].code);
	std::vector<double> sorted = slope;
	std::nth_element(sorted.begin(), sorted.begin() + m / 2, sorted.end());
	const double floor_slope = std::max(1e-6, 1e-2 * std::fabs(sorted[m / 2]));
	std::vector<double> resid(m);
	for (int p = 0; p < ps.pixels(); p++) {
		const int s0 = ps.begin[p], s1 = ps.begin[p + 1];
		double sw = 0.0, e = 0.0;
		for (int s = s0; s < s1; s++) {
			sw += w[s];
			e += w[s] * (poly.value(samples[s].code) - samples[s].log_t);
		}
		e /= sw;
		for (int s = s0; s < s1; s++) {
			const double d = std::max(slope[s], floor_slope);
			resid[s] = (poly.value(samples[s].code) - samples[s].log_t - e) / d;
		}
	}
	constexpr int kVarBins = 32;
	std::vector<double> var(kVarBins, 0.0);
	std::vector<int> n_bin(kVarBins, 0);
	auto vbin = [&](double code) {
		return std::min(kVarBins - 1,
				std::max(0, static_cast<int>((code - lo) / (hi - lo) * kVarBins)));
	};
	double var_all = 0.0;
	for (int s = 0; s < m; s++) {
		var[vbin(samples[s].code)] += resid[s] * resid[s];
		n_bin[vbin(samples[s].code)]++;
		var_all += resid[s] * resid[s];
	}
	var_all = std::max(var_all / m, 1e-12);
	for (int k = 0; k < kVarBins; k++) {
		/* Sparse bins lean on the overall variance. */
		var[k] = (var[k] + 10.0 * var_all) / (n_bin[k] + 10.0);
		var[k] = std::max(var[k], 1e-2 * var_all);
	}
	for (int s = 0; s < m; s++) {
		const double d = std::max(slope[s], floor_slope);
		w[s] = density[s] / (d * d * var[vbin(samples[s].code)]);
	}
}

/* Basis T_1..T_d of every sample (T_0 is absorbed by the per-pixel E_i). */
cv::Mat chebyshev_basis(const Poly &poly, const std::vector<Sample> &samples, int degree)
{
	const int m = static_cast<int>(samples.size());
	cv::Mat basis(m, degree, CV_64F);
	std::vector<double> t(degree + 1);
	for (int s = 0; s < m; s++) {
		chebyshev(poly.x(samples[s].code), degree, t.data(), nullptr);
		for (int n = 1; n <= degree; n++)
			basis.at<double>(s, n - 1) = t[n];
	}
	return basis;
}

/* One weighted least-squares solve of g's coefficients, each pixel's own
 * ln E removed by centring its rows; sets poly->c[1..d]. */
bool solve_weighted(const PixelSamples &ps, const cv::Mat &basis, const std::vector<double> &w,
		    int degree, Poly *poly, std::string *error)
{
	const std::vector<Sample> &samples = ps.samples;
	const int m = static_cast<int>(samples.size());
	cv::Mat a(m, degree, CV_64F), b(m, 1, CV_64F), coef;
	for (int p = 0; p < ps.pixels(); p++) {
		const int s0 = ps.begin[p], s1 = ps.begin[p + 1];
		double sw = 0.0, mb = 0.0;
		std::vector<double> ma(degree, 0.0);
		for (int s = s0; s < s1; s++) {
			sw += w[s];
			mb += w[s] * samples[s].log_t;
			for (int n = 0; n < degree; n++)
				ma[n] += w[s] * basis.at<double>(s, n);
		}
		mb /= sw;
		for (double &v : ma)
			v /= sw;
		for (int s = s0; s < s1; s++) {
			const double r = std::sqrt(w[s]);
			b.at<double>(s) = r * (samples[s].log_t - mb);
			for (int n = 0; n < degree; n++)
				a.at<double>(s, n) = r * (basis.at<double>(s, n) - ma[n]);
		}
	}
	if (!cv::solve(a, b, coef, cv::DECOMP_QR)) {
		set_error(error, "the least-squares problem is singular (too few distinct codes)");
		return false;
	}
	poly->c[0] = 0.0;
	for (int n = 1; n <= degree; n++)
		poly->c[n] = coef.at<double>(n - 1);
	return true;
}

/* RMS of the residuals, unweighted, in ln exposure and in code units. */
void residual_rms(const Poly &poly, const PixelSamples &ps, double *rms_log, double *rms_code)
{
	const std::vector<Sample> &samples = ps.samples;
	double sum_log = 0.0, sum_code = 0.0;
	for (int p = 0; p < ps.pixels(); p++) {
		const int s0 = ps.begin[p], s1 = ps.begin[p + 1];
		double e = 0.0;
		for (int s = s0; s < s1; s++)
			e += poly.value(samples[s].code) - samples[s].log_t;
		e /= (s1 - s0);
		for (int s = s0; s < s1; s++) {
			const double r = poly.value(samples[s].code) - samples[s].log_t - e;
			sum_log += r * r;
			const double rc = r / poly.derivative(samples[s].code);
			sum_code += rc * rc;
		}
	}
	*rms_log = std::sqrt(sum_log / samples.size());
	*rms_code = std::sqrt(sum_code / samples.size());
}

} /* namespace */

bool calibrate_response(const std::vector<SweepImage> &images,
			const CalibrationOptions &options, CalibrationResult *result,
			std::string *error)
{
	const int count = static_cast<int>(images.size());
	SweepSpan span;
	if (!check_options(count, options, error) || !check_images(images, error) ||
	    !check_exposures(images, options, &span, error))
		return false;
	const std::vector<cv::Point> where = sample_locations(images[0].luma.size(), options);
	const PixelSamples raw = unclipped_samples(images, span, where, options);
	double keep_lo, keep_hi;
	well_filled_range(raw.samples, options, &keep_lo, &keep_hi);

	/*
	 * Fit on [keep_lo, keep_hi]. Where the fitted g does not rise near an
	 * end of that range (there the noise floor or the clipping bias the
	 * codes), narrow the range to the rising run around the median code,
	 * less a margin, and fit again.
	 */
	constexpr int kRounds = 4;
	const int degree = options.degree;
	PixelSamples fit;
	double lo = 1.0, hi = 0.0;
	int refits = 0;
	Poly poly;
	poly.log_code = options.basis == CalibrationOptions::Basis::LogCode;
	for (int round = 0;; round++) {
		fit = samples_within(raw, keep_lo, keep_hi, &lo, &hi);
		const int pixels = fit.pixels();
		if (pixels < 2 * degree) {
			set_error(error, "too few usable pixels: " + std::to_string(pixels) + " of " +
						 std::to_string(where.size()) +
						 " sampled are unclipped in at least 2 images "
						 "(is the sweep too short, or the scene moving?)");
			return false;
		}
		if (lo > options.coverage_low || hi < options.coverage_high) {
			set_error(error, "the usable codes span only " + short_double(lo) + ".." +
						 short_double(hi) + "; they must reach below " +
						 short_double(options.coverage_low) + " and above " +
						 short_double(options.coverage_high) +
						 ": extend the sweep to " +
						 (hi < options.coverage_high ? "longer" : "shorter") +
						 " exposures" +
						 (refits > 0 ? " (the range was narrowed where the fit "
							       "did not rise)"
							     : ""));
			return false;
		}

		poly.lo = lo;
		poly.hi = hi;
		poly.c.assign(degree + 1, 0.0);
		const cv::Mat basis = chebyshev_basis(poly, fit.samples, degree);
		const std::vector<double> density = density_weights(fit.samples, lo, hi, options.equalise);
		std::vector<double> w(density);
		const int passes = std::max(1, options.iterations);
		for (int pass = 0; pass < passes; pass++) {
			if (pass > 0)
				reweigh(poly, fit, density, lo, hi, &w);
			if (!solve_weighted(fit, basis, w, degree, &poly, error))
				return false;
		}

		/* Rising over the whole range? */
		const int m = static_cast<int>(fit.samples.size());
		const int checks = std::max(options.table_samples, 256);
		auto check_code = [&](int j) { return lo + (hi - lo) * j / (checks - 1); };
		std::vector<char> rising(checks);
		int first_bad = -1;
		for (int j = 0; j < checks; j++) {
			rising[j] = poly.derivative(check_code(j)) > 0.0;
			if (!rising[j] && first_bad < 0)
				first_bad = j;
		}
		if (first_bad < 0)
			break;

		std::vector<double> codes_sorted(m);
		for (int s = 0; s < m; s++)
			codes_sorted[s] = fit.samples[s].code;
		std::nth_element(codes_sorted.begin(), codes_sorted.begin() + m / 2,
				 codes_sorted.end());
		const int jm = std::min(checks - 1, std::max(0, static_cast<int>(std::lround(
						(codes_sorted[m / 2] - lo) / (hi - lo) * (checks - 1)))));
		if (!rising[jm] || round == kRounds - 1) {
			set_error(error, "the fitted g is not increasing at I = " +
						 short_double(check_code(first_bad)) + " (valid range " +
						 short_double(lo) + ".." + short_double(hi) +
						 "); the sweep of " + std::to_string(count) +
						 " images spans " + short_double(span.stops) +
						 " stops, steps up to " + short_double(span.widest) +
						 " stops: use a longer sweep, steps of at most "
						 "1 stop, another degree or a higher clip-low");
			return false;
		}
		int j0 = jm, j1 = jm;
		while (j0 > 0 && rising[j0 - 1])
			j0--;
		while (j1 < checks - 1 && rising[j1 + 1])
			j1++;
		const double margin = 0.02 * (hi - lo);
		if (j0 > 0)
			keep_lo = std::max(keep_lo, check_code(j0) + margin);
		if (j1 < checks - 1)
			keep_hi = std::min(keep_hi, check_code(j1) - margin);
		if (keep_lo > options.coverage_low || keep_hi < options.coverage_high) {
			set_error(error, "the fitted g is not increasing at I = " +
						 short_double(check_code(first_bad)) +
						 ", and where it rises (" + short_double(keep_lo) + ".." +
						 short_double(keep_hi) + ") does not reach from " +
						 short_double(options.coverage_low) + " to " +
						 short_double(options.coverage_high) + "; the sweep of " +
						 std::to_string(count) + " images spans " +
						 short_double(span.stops) + " stops, steps up to " +
						 short_double(span.widest) +
						 " stops: use more exposures, unequal steps, another "
						 "degree or a higher clip-low");
			return false;
		}
		refits++;
	}

	CalibrationResult r;
	residual_rms(poly, fit, &r.rms_log, &r.rms_code);
	const double anchor = std::min(hi, std::max(lo, options.anchor));
	poly.c[0] = std::log(anchor) - poly.value(anchor);

	const int n = options.table_samples;
	std::vector<double> codes(n), g(n);
	for (int j = 0; j < n; j++) {
		codes[j] = j == n - 1 ? hi : lo + (hi - lo) * j / (n - 1);
		g[j] = poly.value(codes[j]);
	}
	if (!CameraResponse::from_samples(codes, g, &r.response, error, "calibrated"))
		return false;
	/* Exactly at the anchor, also between two table samples. */
	r.response = r.response.anchored(anchor, std::log(anchor));
	r.coefficients = poly.c;
	r.domain_lo = lo;
	r.domain_hi = hi;
	r.pixels_used = fit.pixels();
	r.samples_used = static_cast<int>(fit.samples.size());
	r.refits = refits;
	*result = std::move(r);
	return true;
}

} /* namespace autoexposure */
