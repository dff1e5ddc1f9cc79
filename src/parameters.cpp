/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/parameters.h"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace autoexposure {

void ParameterTable::add(const ParameterInfo &info, double *storage)
{
	info_.push_back(info);
	info_.back().kind = ParameterKind::Number;
	storage_.push_back({storage, nullptr});
	*storage = info.default_value;
}

void ParameterTable::add_switch(const std::string &name, bool default_on,
				const std::string &description, bool *storage)
{
	info_.push_back({name, 0.0, 1.0, default_on ? 1.0 : 0.0, description,
			 ParameterKind::Boolean});
	storage_.push_back({nullptr, storage});
	*storage = default_on;
}

bool ParameterTable::set(const ParameterList &values, std::string *error)
{
	std::vector<std::pair<std::size_t, double>> staged;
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
		if (p.kind == ParameterKind::Boolean && value != 0.0 && value != 1.0) {
			if (error) {
				char buf[256];
				std::snprintf(buf, sizeof(buf),
					      "parameter \"%s\" = %g is not a boolean: give true/false "
					      "or 1/0 (%s)",
					      name.c_str(), value, p.description.c_str());
				*error = buf;
			}
			return false;
		}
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
		staged.emplace_back(i, value);
	}
	for (const auto &[i, value] : staged) {
		if (storage_[i].flag)
			*storage_[i].flag = value != 0.0;
		else
			*storage_[i].number = value;
	}
	return true;
}

std::string ParameterTable::to_string() const
{
	std::string s;
	for (std::size_t i = 0; i < info_.size(); i++) {
		s += (i ? "," : "") + info_[i].name + "=";
		if (storage_[i].flag) {
			s += *storage_[i].flag ? "true" : "false";
			continue;
		}
		char buf[32];
		auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), *storage_[i].number);
		(void)ec;
		s += std::string(buf, end);
	}
	return s;
}

} /* namespace autoexposure */
