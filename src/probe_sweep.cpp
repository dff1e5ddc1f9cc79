/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/probe_sweep.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace autoexposure {

const ProbeSweep::Probe *ProbeSweep::find(int offset) const
{
	for (const Probe &p : probes_)
		if (p.scored && p.offset == offset)
			return &p;
	return nullptr;
}

void ProbeSweep::start(double centre, double score, double ratio, int max_probes, double lower,
		       double upper, int falls, bool predict)
{
	falls_ = std::max(1, falls);
	predict_ = predict;
	drop_now_ = drop_;
	centre_ = centre;
	step_ = std::log(ratio);
	lower_ = lower;
	upper_ = upper;
	max_probes_ = max_probes;
	probes_.assign(1, Probe{0, score, true});
	next_up_ = next_down_ = 1;
	up_done_ = down_done_ = false;
	next_is_up_ = true;
	close_sides();
}

void ProbeSweep::close_sides()
{
	/* No probe past the limits: the camera could not take it as asked. */
	if (next_up_ > max_probes_ || centre_ + next_up_ * step_ > upper_)
		up_done_ = true;
	if (next_down_ > max_probes_ || centre_ - next_down_ * step_ < lower_)
		down_done_ = true;
}

void ProbeSweep::observe(double x, double score, double tolerance)
{
	for (Probe &p : probes_) {
		if (p.scored || std::fabs(x - (centre_ + p.offset * step_)) > tolerance)
			continue;
		p.scored = true;
		p.score = score;
		/* The side stops once its last `falls` probes each scored below the
		 * probe before them (towards the centre). */
		const int dir = p.offset > 0 ? 1 : -1;
		bool stop = true;
		for (int k = 0; k < falls_ && stop; k++) {
			const Probe *outer = find(p.offset - k * dir);
			const int inner = p.offset - (k + 1) * dir;
			const Probe *in = inner * dir >= 0 ? find(inner) : nullptr;
			stop = outer && in && in->score > outer->score;
		}
		if (!stop && drop_now_ > 0.0) {
			/* A deep fall (the cliff past a clipping peak) stops it at once. */
			const Probe *in = find(p.offset - dir);
			double best_score = 0.0;
			best(&best_score);
			stop = in && in->score > p.score && p.score < drop_now_ * best_score;
		}
		if (!stop && predict_) {
			/* The peak the side's last three probes predict is already asked for. */
			const Probe *mid = find(p.offset - dir);
			const Probe *in = find(p.offset - 2 * dir);
			const int asked = dir > 0 ? next_up_ - 1 : next_down_ - 1;
			stop = mid && in &&
			       std::abs(mid->offset) +
					       parabola_vertex_unclamped(in->score, mid->score, p.score) <=
				       asked;
		}
		if (stop)
			(dir > 0 ? up_done_ : down_done_) = true;
		break;
	}
	close_sides();
}

double ProbeSweep::next()
{
	const bool up = next_is_up_ ? !up_done_ : down_done_;
	const int offset = up ? next_up_++ : -(next_down_++);
	next_is_up_ = !up;
	probes_.push_back(Probe{offset, 0.0, false});
	close_sides();
	return centre_ + offset * step_;
}

int ProbeSweep::in_flight() const
{
	return static_cast<int>(std::count_if(probes_.begin(), probes_.end(),
					      [](const Probe &p) { return !p.scored; }));
}

double ProbeSweep::best(double *score) const
{
	const Probe *b = nullptr;
	for (const Probe &p : probes_)
		if (p.scored && (!b || p.score > b->score))
			b = &p;
	if (score)
		*score = b ? b->score : 0.0;
	return b ? centre_ + b->offset * step_ : centre_;
}

void ProbeSweep::refine_around_best(double ratio, double lower, double upper, bool predict)
{
	double best_score = 0.0;
	const double b = best(&best_score);
	const double coarse = step_, fine = std::log(ratio);
	const int probes = std::max(1, static_cast<int>(std::ceil(coarse / fine - 1e-9)));
	start(b, best_score, ratio, probes, std::max(b - coarse, lower), std::min(b + coarse, upper), 1,
	      predict);
}

double ProbeSweep::estimate() const
{
	const Probe *best = nullptr;
	for (const Probe &p : probes_)
		if (p.scored && (!best || p.score > best->score))
			best = &p;
	if (!best)
		return centre_;
	const Probe *lo = nullptr, *hi = nullptr;
	for (const Probe &p : probes_) {
		if (p.scored && p.offset == best->offset - 1)
			lo = &p;
		if (p.scored && p.offset == best->offset + 1)
			hi = &p;
	}
	double offset = best->offset;
	if (lo && hi)
		offset += parabola_vertex(lo->score, best->score, hi->score);
	return centre_ + offset * step_;
}

double ProbeSweep::parabola_vertex_unclamped(double s_in, double s_mid, double s_out)
{
	/* s(t) = a t² + b t + c through t = −1, 0, 1: the vertex is at −b/2a. */
	const double a = 0.5 * (s_in + s_out) - s_mid;
	const double b = 0.5 * (s_out - s_in);
	if (!(a < 0.0))
		return std::numeric_limits<double>::infinity();
	return -b / (2.0 * a);
}

double ProbeSweep::parabola_vertex(double s_lo, double s_mid, double s_hi)
{
	const double v = parabola_vertex_unclamped(s_lo, s_mid, s_hi);
	return std::isinf(v) ? 0.0 : std::clamp(v, -0.5, 0.5);
}

} /* namespace autoexposure */
