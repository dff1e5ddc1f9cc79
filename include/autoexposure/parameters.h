/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace autoexposure {

/** A number within a range, or an on/off switch (0/1, true/false). */
enum class ParameterKind { Number, Boolean };

/** One named tunable of an algorithm, with its range and meaning. */
struct ParameterInfo {
	std::string name;
	double min_value;
	double max_value;
	double default_value;
	std::string description;
	/* A Boolean has the range 0..1 and takes only 0 or 1. */
	ParameterKind kind = ParameterKind::Number;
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
	/** Registers the switch @p name, set from 0 or 1 only, and sets it to @p default_on. */
	void add_switch(const std::string &name, bool default_on, const std::string &description,
			bool *storage);

	bool set(const ParameterList &values, std::string *error);
	const std::vector<ParameterInfo> &info() const { return info_; }
	/** "name=value" pairs of the current values, comma separated (switches true/false). */
	std::string to_string() const;

private:
	std::vector<ParameterInfo> info_;
	/* Exactly one of the two is set, by the kind. */
	struct Storage {
		double *number;
		bool *flag;
	};
	std::vector<Storage> storage_;
};

} /* namespace autoexposure */
