/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "run_measure.h"

#include <cmath>

namespace autoexposure::bench {

std::vector<Column> FeatureMeasure::columns() const
{
	const auto whole = printf_format("%.0f");
	return {
		{"fast", "FAST", whole},
		{"shi_tomasi", "Shi-Tomasi", whole},
		{"sift", "SIFT", whole},
		{"oracle_fast", "FAST @oracle", whole},
		{"oracle_shi_tomasi", "Shi-Tomasi @oracle", whole},
		{"oracle_sift", "SIFT @oracle", whole},
	};
}

void FeatureMeasure::oracle_frame(const ImageView &image)
{
	oracle_ = counter_.count(image);
}

void FeatureMeasure::begin_run(const RunInfo &info)
{
	run_frames_ = info.frames;
	counted_ = 0;
	run_sum_ = {};
}

void FeatureMeasure::observe(const FrameContext &frame, const ControllerOutput &output)
{
	(void)output;
	if (static_cast<int>(frame.frame) < run_frames_ - final_frames_ || !frame.image)
		return;
	const FeatureCounts c = counter_.count(*frame.image);
	run_sum_.fast += c.fast;
	run_sum_.shi_tomasi += c.shi_tomasi;
	run_sum_.sift += c.sift;
	counted_++;
}

void FeatureMeasure::fill(ResultTable *table) const
{
	const double n = counted_ > 0 ? counted_ : std::nan("");
	table->set("fast", run_sum_.fast / n);
	table->set("shi_tomasi", run_sum_.shi_tomasi / n);
	table->set("sift", run_sum_.sift / n);
	table->set("oracle_fast", oracle_.fast);
	table->set("oracle_shi_tomasi", oracle_.shi_tomasi);
	table->set("oracle_sift", oracle_.sift);
}

} /* namespace autoexposure::bench */
