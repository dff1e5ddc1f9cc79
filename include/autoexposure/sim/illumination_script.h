/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "autoexposure/sim/spec_parser.h"

namespace autoexposure::sim {

/** Layer names a script may address; "all" addresses every layer. */
extern const char *const kLayerDaylight;
extern const char *const kLayerLamp;
extern const char *const kLayerAll;
/** The light on a TargetScript's target (not a scene layer). */
extern const char *const kLayerTarget;

/**
 * How the light of each scene layer changes over time, as a product of terms.
 *
 * Syntax: terms "name,key=value,…" separated by ';'. Every term takes
 * layer=daylight|lamp|target|all (default all, except sunset: daylight;
 * target: the light on a TargetScript's target). Frames
 * count from 0 at stream start.
 *   constant[,factor=F]                      F (default 1) for ever
 *   ramp,to=B[,from=A][,start=S],frames=N    A (default 1) until S (default 0),
 *                                            linear to B over N frames, then B
 *   step,frame=K,factor=F[,before=A]         A (default 1) before frame K, F from K
 *   sunset,frames=N[,stops=S][,start=K]      daylight falls smoothly (smoothstep
 *                                            in stops) by S (default 8) stops
 *                                            over N frames from frame K
 *   sunrise,frames=N[,stops=S][,start=K]     the reverse: daylight S stops down
 *                                            until K, smoothly up to 1 over N frames
 *   square,period=N[,on=A][,off=B][,start=K]
 *                                            a light switched on and off: A
 *                                            (default 1) for the first half
 *                                            of every N frames from frame K
 *                                            (default 0), B (default 0) for
 *                                            the second half and before K
 *   flicker,hz=F[,depth=D][,phase=P]         light ∝ 1 + D·sin(2πF·t + P°)
 *                                            (D default 1, P default 0),
 *                                            averaged over the shutter so the
 *                                            exposure time interacts with it
 * Example: "sunset,frames=300,stops=8;step,layer=lamp,frame=150,factor=0".
 */
class IlluminationScript
{
public:
	/** The constant script: every layer at factor 1. */
	IlluminationScript() = default;

	/** Parses @p text; on failure *script is untouched and *error says why. */
	static bool parse(const std::string &text, IlluminationScript *script,
			  std::string *error);

	/**
	 * Mean light factor of @p layer during the shutter of frame @p frame,
	 * which opens at @p time_s (stream time) and lasts @p exposure_s.
	 */
	double factor(const std::string &layer, std::uint64_t frame,
		      double time_s, double exposure_s) const;

	bool is_constant() const { return terms_.empty(); }

private:
	enum class Kind { Constant, Ramp, Step, Sunset, Sunrise, Square, Flicker };
	struct Term {
		Kind kind;
		std::string layer;
		double a;      /**< factor, from, before, on; flicker: depth */
		double b;      /**< to, after, off; sunset: stops; flicker: Hz */
		double start;  /**< first frame; flicker: phase, radians */
		double frames; /**< duration in frames; square: period */
	};

	static bool parse_term(const SpecTerm &spec, Term *term,
			       std::string *error);
	static double evaluate(const Term &term, std::uint64_t frame,
			       double time_s, double exposure_s);

	std::vector<Term> terms_;
};

} /* namespace autoexposure::sim */
