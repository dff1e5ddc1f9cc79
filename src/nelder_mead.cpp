/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/nelder_mead.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace autoexposure {

std::vector<double> NelderMead::bounded(std::vector<double> x) const
{
	const std::vector<double> &best = x_.empty() ? x0_ : x_[0];
	for (std::size_t k = 0; k < x.size(); k++) {
		if (k < options_.max_step.size() && options_.max_step[k] > 0.0 && k < best.size())
			x[k] = std::clamp(x[k], best[k] - options_.max_step[k],
					  best[k] + options_.max_step[k]);
		if (k < options_.lower.size())
			x[k] = std::max(x[k], options_.lower[k]);
		if (k < options_.upper.size())
			x[k] = std::min(x[k], options_.upper[k]);
	}
	return x;
}

std::vector<double> NelderMead::along(const std::vector<double> &from,
				       const std::vector<double> &to, double t) const
{
	std::vector<double> x(from.size());
	for (std::size_t k = 0; k < x.size(); k++)
		x[k] = from[k] + t * (to[k] - from[k]);
	return bounded(std::move(x));
}

void NelderMead::start(const std::vector<double> &x0, const std::vector<double> &steps,
		       const NelderMeadOptions &options)
{
	options_ = options;
	x0_.clear();
	x_.clear();
	x0_ = bounded(x0);
	const std::size_t n = x0_.size();
	x_.push_back(x0_);
	for (std::size_t k = 0; k < n; k++) {
		std::vector<double> x = x0_;
		const double step = k < steps.size() ? steps[k] : 0.0;
		x[k] = x0_[k] + step;
		x = bounded(x);
		if (x[k] == x0_[k] || std::fabs(x[k] - x0_[k]) < 0.5 * std::fabs(step)) {
			/* The box cuts the step: go the other way if that is longer. */
			std::vector<double> other = x0_;
			other[k] = x0_[k] - step;
			other = bounded(other);
			if (std::fabs(other[k] - x0_[k]) > std::fabs(x[k] - x0_[k]))
				x = other;
		}
		x_.push_back(x);
	}
	f_.assign(n + 1, HUGE_VAL);
	evaluated_ = 0;
	evaluations_ = 0;
	phase_ = Phase::Init;
	trial_ = x_[0];
}

void NelderMead::start(const std::vector<double> &x0, double f0, const std::vector<double> &steps,
		       const NelderMeadOptions &options)
{
	start(x0, steps, options);
	tell(f0);
}

const std::vector<double> &NelderMead::best() const
{
	if (x_.empty())
		return x0_;
	if (phase_ == Phase::Init || phase_ == Phase::Shrink) {
		/* Not sorted yet: the best of those with a value. */
		std::size_t b = 0;
		for (std::size_t i = 1; i < x_.size(); i++)
			if (f_[i] < f_[b])
				b = i;
		return x_[b];
	}
	return x_[0];
}

double NelderMead::best_value() const
{
	return f_.empty() ? HUGE_VAL : *std::min_element(f_.begin(), f_.end());
}

double NelderMead::size() const
{
	if (x_.empty() || phase_ == Phase::Init || phase_ == Phase::Idle)
		return HUGE_VAL;
	double s = 0.0;
	for (std::size_t i = 1; i < x_.size(); i++)
		for (std::size_t k = 0; k < x_[i].size(); k++)
			s = std::max(s, std::fabs(x_[i][k] - x_[0][k]));
	return s;
}

void NelderMead::sort()
{
	std::vector<std::size_t> order(x_.size());
	std::iota(order.begin(), order.end(), 0);
	std::stable_sort(order.begin(), order.end(),
			 [&](std::size_t a, std::size_t b) { return f_[a] < f_[b]; });
	std::vector<std::vector<double>> x;
	std::vector<double> f;
	for (std::size_t i : order) {
		x.push_back(x_[i]);
		f.push_back(f_[i]);
	}
	x_.swap(x);
	f_.swap(f);
}

void NelderMead::next_iteration()
{
	sort();
	const std::size_t n = x0_.size();
	centroid_.assign(n, 0.0);
	for (std::size_t i = 0; i < n; i++)
		for (std::size_t k = 0; k < n; k++)
			centroid_[k] += x_[i][k] / static_cast<double>(n);
	/* x_r = c + α (c − x_worst) */
	reflected_ = along(centroid_, x_[n], -options_.reflection);
	trial_ = reflected_;
	phase_ = Phase::Reflect;
}

void NelderMead::replace_worst(const std::vector<double> &x, double f)
{
	x_.back() = x;
	f_.back() = f;
	next_iteration();
}

void NelderMead::begin_shrink()
{
	/* x_i = x_best + σ (x_i − x_best), each needing a new value. */
	for (std::size_t i = 1; i < x_.size(); i++) {
		for (std::size_t k = 0; k < x_[i].size(); k++)
			x_[i][k] = x_[0][k] + options_.shrink * (x_[i][k] - x_[0][k]);
		f_[i] = HUGE_VAL;
	}
	evaluated_ = 1;
	trial_ = x_[1];
	phase_ = Phase::Shrink;
}

void NelderMead::tell(double value)
{
	if (!std::isfinite(value))
		value = HUGE_VAL;
	if (phase_ == Phase::Idle)
		return;
	evaluations_++;
	const std::size_t n = x0_.size();
	switch (phase_) {
	case Phase::Idle:
		return;
	case Phase::Init:
	case Phase::Shrink:
		f_[evaluated_++] = value;
		if (evaluated_ < x_.size())
			trial_ = x_[evaluated_];
		else
			next_iteration();
		return;
	case Phase::Reflect:
		reflected_value_ = value;
		if (value < f_[0]) {
			trial_ = along(centroid_, reflected_, options_.expansion);
			phase_ = Phase::Expand;
		} else if (value < f_[n - 1]) {
			replace_worst(reflected_, value);
		} else if (value < f_[n]) {
			trial_ = along(centroid_, reflected_, options_.contraction);
			phase_ = Phase::OutsideContraction;
		} else {
			trial_ = along(centroid_, x_[n], options_.contraction);
			phase_ = Phase::InsideContraction;
		}
		return;
	case Phase::Expand:
		if (value < reflected_value_)
			replace_worst(trial_, value);
		else
			replace_worst(reflected_, reflected_value_);
		return;
	case Phase::OutsideContraction:
		if (value <= reflected_value_)
			replace_worst(trial_, value);
		else
			begin_shrink();
		return;
	case Phase::InsideContraction:
		if (value < f_[n])
			replace_worst(trial_, value);
		else
			begin_shrink();
		return;
	}
}

} /* namespace autoexposure */
