/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/probe_budget.h"

#include <algorithm>
#include <cmath>

namespace autoexposure {

void ProbeBudget::configure(double share, int window_frames)
{
	share_ = std::isfinite(share) ? std::min(std::max(share, 0.0), 1.0) : 1.0;
	window_.assign(static_cast<std::size_t>(std::max(window_frames, 1)), 0);
	/* The epsilon keeps 0.1 × 100 at 10 probes, not 9.999… */
	cap_ = static_cast<int>(std::floor(share_ * window_.size() + 1e-9));
	spacing_ = cap_ > 0 ? window_.size() / static_cast<std::size_t>(cap_) : window_.size();
	clear();
}

void ProbeBudget::clear()
{
	std::fill(window_.begin(), window_.end(), 0);
	next_ = 0;
	recorded_ = 0;
	probes_ = 0;
	since_probe_ = window_.size(); /* nothing recorded: the first probe may come at once */
}

bool ProbeBudget::allows() const
{
	if (!limited())
		return true;
	/* The record about to be overwritten leaves the window the new one ends. */
	const int leaving = recorded_ >= window_.size() ? window_[next_] : 0;
	return probes_ - leaving + 1 <= cap_ && since_probe_ + 1 >= spacing_;
}

void ProbeBudget::record(bool probe)
{
	if (recorded_ >= window_.size())
		probes_ -= window_[next_];
	else
		recorded_++;
	window_[next_] = probe ? 1 : 0;
	probes_ += probe ? 1 : 0;
	next_ = (next_ + 1) % window_.size();
	since_probe_ = probe ? 0 : since_probe_ + 1;
}

double ProbeBudget::share_used() const
{
	return static_cast<double>(probes_) / static_cast<double>(window_.size());
}

} /* namespace autoexposure */
