/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace autoexposure::sim {

/**
 * One term of a script such as "ramp,from=1,to=0.5,frames=60": a name and
 * its key=value fields, in the spirit of a GstStructure string (which the
 * core cannot use). Type casts like "(double)2" are accepted and ignored.
 */
struct SpecTerm {
	std::string name;
	std::vector<std::pair<std::string, std::string>> fields;
};

/**
 * The whole of @p text (leading blanks and a '+' allowed) as a finite
 * number with a decimal point, whatever the process locale; false otherwise.
 */
bool parse_number(const std::string &text, double *value);

/**
 * Splits "name,key=value,…;name,…" into terms. Blank terms (a trailing ';')
 * are skipped. False and a reason in *error on an empty name, a field without
 * '=', or a key given twice.
 */
bool parse_spec_list(const std::string &text, std::vector<SpecTerm> *terms,
		     std::string *error);

/**
 * parse_spec_list() of a script that is exactly one term (a motion, a
 * target, an object): otherwise false and "@p what takes exactly one term:
 * @p usage" in *error.
 */
bool parse_single_spec(const std::string &text, const char *what, const char *usage,
		       SpecTerm *term, std::string *error);

/**
 * Reads typed fields out of one term and remembers which it has seen, so a
 * misspelt key is reported instead of silently ignored.
 */
class SpecFieldReader
{
public:
	explicit SpecFieldReader(const SpecTerm &term);

	/**
	 * Reads @p key as a finite number in [min_value, max_value]. A missing
	 * optional key leaves *value untouched and succeeds.
	 */
	bool number(const char *key, double *value, double min_value,
		    double max_value, bool required, std::string *error);
	/** Reads @p key as a word that must be one of @p allowed. */
	bool word(const char *key, std::string *value,
		  const std::vector<std::string> &allowed, std::string *error);
	/** False when the term holds a key none of the reads above asked for. */
	bool all_used(std::string *error) const;

private:
	const std::string *find(const char *key);

	const SpecTerm &term_;
	std::vector<bool> used_;
};

/**
 * A script that is "none" or one term named @p kind (a motion "pan", a
 * target "tag", an object "box"): parse_single_spec(), then @p read_fields
 * when the term is @p kind, then SpecFieldReader::all_used(), so every
 * script of this form refuses the same mistakes with the same words. Any
 * other name: "unknown @p what "NAME" (none, @p kind)" in *error.
 */
bool parse_none_or_term(
	const std::string &text, const char *what, const char *kind, const char *usage,
	const std::function<bool(const SpecTerm &, SpecFieldReader &, std::string *)> &read_fields,
	std::string *error);

} /* namespace autoexposure::sim */
