/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace autoexposure {

/** One named tunable of an algorithm, with its range and meaning. */
struct ParameterInfo {
	std::string name;
	double min_value;
	double max_value;
	double default_value;
	std::string description;
};

using ParameterList = std::vector<std::pair<std::string, double>>;

/**
 * The tunables of one algorithm. Values are set all or nothing: one unknown
 * name or out-of-range value rejects the whole list and keeps the old values.
 */
class ParameterTable
{
public:
	/** Registers @p storage as the tunable @p info.name and sets it to its default. */
	void add(const ParameterInfo &info, double *storage);

	bool set(const ParameterList &values, std::string *error);
	const std::vector<ParameterInfo> &info() const { return info_; }
	/** "name=value" pairs of the current values, comma separated. */
	std::string to_string() const;

private:
	std::vector<ParameterInfo> info_;
	std::vector<double *> storage_;
};

} /* namespace autoexposure */
