/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/parameters.h"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace autoexposure {

void ParameterTable::add(const ParameterInfo &info, double *storage)
{
	info_.push_back(info);
	storage_.push_back(storage);
	*storage = info.default_value;
}

bool ParameterTable::set(const ParameterList &values, std::string *error)
{
	std::vector<std::pair<double *, double>> staged;
	for (const auto &[name, value] : values) {
		std::size_t i = 0;
		while (i < info_.size() && info_[i].name != name)
			i++;
		if (i == info_.size()) {
			if (error) {
				*error = "unknown parameter \"" + name + "\"; known:";
				for (const ParameterInfo &p : info_)
					*error += " " + p.name;
				if (info_.empty())
					*error += " (none)";
			}
			return false;
		}
		const ParameterInfo &p = info_[i];
		if (!std::isfinite(value) || value < p.min_value || value > p.max_value) {
			if (error) {
				char buf[256];
				std::snprintf(buf, sizeof(buf),
					      "parameter \"%s\" = %g is outside %g..%g (%s)",
					      name.c_str(), value, p.min_value, p.max_value,
					      p.description.c_str());
				*error = buf;
			}
			return false;
		}
		staged.emplace_back(storage_[i], value);
	}
	for (const auto &[storage, value] : staged)
		*storage = value;
	return true;
}

std::string ParameterTable::to_string() const
{
	std::string s;
	for (std::size_t i = 0; i < info_.size(); i++) {
		char buf[32];
		auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), *storage_[i]);
		(void)ec;
		s += (i ? "," : "") + info_[i].name + "=" + std::string(buf, end);
	}
	return s;
}

} /* namespace autoexposure */
