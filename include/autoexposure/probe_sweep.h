/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <vector>

namespace autoexposure {

/**
 * A pipelined sweep of exposure values around a centre, for metrics that
 * can only be measured on frames taken with a setting: one new probe per
 * frame, without waiting for the control delay — x0 · r, x0 / r, x0 · r²,
 * x0 / r², … (alternately, in ln exposure value) — each scored when a frame
 * taken with it arrives. A side stops when its score has fallen `falls`
 * times in a row (each probe below the one nearer the centre), after
 * max_probes, or where the next probe would pass a limit. With `predict`
 * (off by default), a side also stops once the parabola through its last
 * three scored probes is concave with its vertex no further out than the
 * probes already asked for: with a control delay the probes in flight
 * already reach the peak, and further ones would only measure its fall. The estimate is the best probe moved to the vertex of the parabola
 * through it and its two neighbours.
 */
class ProbeSweep
{
public:
	/** Starts at @p centre (ln EV) scored @p score; probes within [@p lower, @p upper];
	 * a side stops after @p falls falls in a row, or (@p predict) at a predicted peak. */
	void start(double centre, double score, double ratio, int max_probes, double lower,
		   double upper, int falls = 1, bool predict = false);

	/** Scores the probe (if any, within @p tolerance in ln EV) a frame taken at @p x was. */
	void observe(double x, double score, double tolerance);

	/**
	 * Starts again around the best scored probe with @p ratio, its probes
	 * within one old step (and [@p lower, @p upper]) each way: the second,
	 * finer stage of a coarse sweep. A side stops at its first fall (or,
	 * with @p predict, at the predicted peak).
	 */
	void refine_around_best(double ratio, double lower, double upper, bool predict = false);

	/** From the next start(): a fall to below @p fraction of the best score
	 * stops its side at once, whatever `falls` asks (0: off). */
	void set_drop(double fraction) { drop_ = fraction; }

	/** Stops the brighter (@p up) or the darker side: nothing more to see there. */
	void close(bool up) { (up ? up_done_ : down_done_) = true; }

	/** Both sides have stopped. */
	bool done() const { return up_done_ && down_done_; }

	/** Probes asked for whose frames have not been scored yet (those in flight). */
	int in_flight() const;

	/** The next probe to ask for (ln EV); only while !done(). */
	double next();

	/** ln EV of the best scored probe (the centre before any), its score in @p score. */
	double best(double *score) const;

	/** ln EV of the best probe moved by parabola_vertex() when both neighbours are scored. */
	double estimate() const;

	/**
	 * Offset (in probe steps, within ±½) of the vertex of the parabola
	 * through scores @p s_lo, @p s_mid, @p s_hi at −1, 0, 1; 0 when it is not
	 * concave.
	 */
	static double parabola_vertex(double s_lo, double s_mid, double s_hi);

	/**
	 * Offset (in probe steps from the middle, towards @p s_out) of the vertex
	 * of the parabola through @p s_in, @p s_mid, @p s_out at −1, 0, 1, not
	 * clamped; +∞ when it is not concave.
	 */
	static double parabola_vertex_unclamped(double s_in, double s_mid, double s_out);

private:
	struct Probe {
		int offset = 0;
		double score = 0.0;
		bool scored = false;
	};
	void close_sides();
	const Probe *find(int offset) const; /* the scored probe at @p offset */

	double centre_ = 0.0;
	double step_ = 0.0;
	double lower_ = 0.0, upper_ = 0.0;
	int max_probes_ = 0;
	std::vector<Probe> probes_;
	int next_up_ = 1, next_down_ = 1;
	bool up_done_ = true, down_done_ = true;
	bool next_is_up_ = true;
	int falls_ = 1;
	bool predict_ = false;
	double drop_ = 0.0;
	double drop_now_ = 0.0; /* drop_ as of the last start() */
};

} /* namespace autoexposure */
