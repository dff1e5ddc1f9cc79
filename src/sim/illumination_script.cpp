/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/illumination_script.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "autoexposure/text_excerpt.h"

namespace autoexposure::sim {

const char *const kLayerDaylight = "daylight";
const char *const kLayerLamp = "lamp";
const char *const kLayerAll = "all";
const char *const kLayerTarget = "target";

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMaxFactor = 1e6;
constexpr double kMaxFrame = 1e12;

double clamp01(double x) { return std::min(1.0, std::max(0.0, x)); }

} /* namespace */

bool IlluminationScript::parse(const std::string &text, IlluminationScript *script,
			       std::string *error)
{
	std::vector<SpecTerm> specs;
	if (!parse_spec_list(text, &specs, error))
		return false;
	if (specs.empty()) {
		*error = "empty illumination script (use \"constant\")";
		return false;
	}

	IlluminationScript parsed;
	for (const SpecTerm &spec : specs) {
		Term term;
		if (!parse_term(spec, &term, error))
			return false;
		/* A plain "constant" is the identity; keep the list short. */
		if (!(term.kind == Kind::Constant && term.a == 1.0))
			parsed.terms_.push_back(term);
	}
	*script = std::move(parsed);
	return true;
}

bool IlluminationScript::parse_term(const SpecTerm &spec, Term *term, std::string *error)
{
	SpecFieldReader r(spec);
	Term t{ Kind::Constant, kLayerAll, 1.0, 1.0, 0.0, 1.0 };
	bool ok = true;

	if (spec.name == "constant") {
		ok = r.number("factor", &t.a, 0.0, kMaxFactor, false, error);
	} else if (spec.name == "ramp") {
		t.kind = Kind::Ramp;
		ok = r.number("from", &t.a, 0.0, kMaxFactor, false, error) &&
		     r.number("to", &t.b, 0.0, kMaxFactor, true, error) &&
		     r.number("start", &t.start, 0.0, kMaxFrame, false, error) &&
		     r.number("frames", &t.frames, 1.0, kMaxFrame, true, error);
	} else if (spec.name == "step") {
		t.kind = Kind::Step;
		ok = r.number("frame", &t.start, 0.0, kMaxFrame, true, error) &&
		     r.number("factor", &t.b, 0.0, kMaxFactor, true, error) &&
		     r.number("before", &t.a, 0.0, kMaxFactor, false, error);
	} else if (spec.name == "sunset") {
		t.kind = Kind::Sunset;
		t.layer = kLayerDaylight;
		t.b = 8.0;
		ok = r.number("frames", &t.frames, 1.0, kMaxFrame, true, error) &&
		     r.number("stops", &t.b, 0.0, 40.0, false, error) &&
		     r.number("start", &t.start, 0.0, kMaxFrame, false, error);
	} else if (spec.name == "sunrise") {
		t.kind = Kind::Sunrise;
		t.layer = kLayerDaylight;
		t.b = 8.0;
		ok = r.number("frames", &t.frames, 1.0, kMaxFrame, true, error) &&
		     r.number("stops", &t.b, 0.0, 40.0, false, error) &&
		     r.number("start", &t.start, 0.0, kMaxFrame, false, error);
	} else if (spec.name == "square") {
		t.kind = Kind::Square;
		t.b = 0.0;
		ok = r.number("period", &t.frames, 2.0, kMaxFrame, true, error) &&
		     r.number("on", &t.a, 0.0, kMaxFactor, false, error) &&
		     r.number("off", &t.b, 0.0, kMaxFactor, false, error) &&
		     r.number("start", &t.start, 0.0, kMaxFrame, false, error);
	} else if (spec.name == "flicker") {
		t.kind = Kind::Flicker;
		double phase_deg = 0.0;
		ok = r.number("hz", &t.b, 1e-3, 1e6, true, error) &&
		     r.number("depth", &t.a, 0.0, 1.0, false, error) &&
		     r.number("phase", &phase_deg, -360.0, 360.0, false, error);
		t.start = phase_deg * kPi / 180.0;
	} else {
		*error = "unknown illumination term \"" + text_excerpt(spec.name) +
			 "\" (constant, ramp, step, sunset, sunrise, square, flicker)";
		return false;
	}

	ok = ok && r.word("layer", &t.layer, { kLayerDaylight, kLayerLamp, kLayerTarget, kLayerAll }, error) &&
	     r.all_used(error);
	if (ok)
		*term = t;
	return ok;
}

double IlluminationScript::evaluate(const Term &t, std::uint64_t frame,
				    double time_s, double exposure_s)
{
	const double n = static_cast<double>(frame);

	switch (t.kind) {
	case Kind::Constant:
		return t.a;
	case Kind::Ramp:
		return t.a + (t.b - t.a) * clamp01((n - t.start) / t.frames);
	case Kind::Step:
		return n < t.start ? t.a : t.b;
	case Kind::Sunset: {
		double p = clamp01((n - t.start) / t.frames);
		return std::exp2(-t.b * p * p * (3.0 - 2.0 * p));
	}
	case Kind::Sunrise: {
		double p = clamp01((n - t.start) / t.frames);
		return std::exp2(-t.b * (1.0 - p * p * (3.0 - 2.0 * p)));
	}
	case Kind::Square:
		if (n < t.start)
			return t.b;
		return std::fmod(n - t.start, t.frames) < t.frames / 2.0 ? t.a : t.b;
	case Kind::Flicker: {
		/* Mean of 1 + D·sin(ωt + φ) over [t, t + E]; the instantaneous value for E → 0. */
		const double w = 2.0 * kPi * t.b;
		const double x0 = w * time_s + t.start;
		const double wE = w * exposure_s;
		double mean_sin = wE < 1e-6 ? std::sin(x0)
					    : (std::cos(x0) - std::cos(x0 + wE)) / wE;
		return std::max(0.0, 1.0 + t.a * mean_sin);
	}
	}
	return 1.0;
}

double IlluminationScript::factor(const std::string &layer, std::uint64_t frame,
				  double time_s, double exposure_s) const
{
	double f = 1.0;
	for (const Term &t : terms_) {
		if (t.layer == kLayerAll || t.layer == layer)
			f *= evaluate(t, frame, time_s, exposure_s);
	}
	return f;
}

} /* namespace autoexposure::sim */
