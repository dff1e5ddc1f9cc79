/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/spec_parser.h"
#include "autoexposure/text_excerpt.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <sstream>
#include <string_view>

namespace autoexposure::sim {

namespace {

std::string trim(const std::string &s)
{
	std::size_t b = 0, e = s.size();
	while (b < e && std::isspace(static_cast<unsigned char>(s[b])))
		b++;
	while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1])))
		e--;
	return s.substr(b, e - b);
}

std::vector<std::string> split(const std::string &s, char sep)
{
	std::vector<std::string> parts;
	std::size_t begin = 0;
	for (;;) {
		std::size_t end = s.find(sep, begin);
		parts.push_back(s.substr(begin, end == std::string::npos ? std::string::npos : end - begin));
		if (end == std::string::npos)
			return parts;
		begin = end + 1;
	}
}

bool is_identifier(const std::string &s)
{
	return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
		return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
	});
}

/* GstStructure strings may carry a type: "(double)2.5" reads as "2.5". */
std::string strip_type_cast(const std::string &value)
{
	if (value.size() > 2 && value[0] == '(') {
		std::size_t close = value.find(')');
		if (close != std::string::npos && is_identifier(value.substr(1, close - 1)))
			return trim(value.substr(close + 1));
	}
	return value;
}

/*
 * The index of the first field whose key an earlier field has, or
 * fields.size(). Sorted views, one allocation: 100 000 keys take
 * milliseconds (comparing each with all before took 12 s; a hash set's
 * 100 000 nodes cost a second under ASan).
 */
std::size_t first_repeated_key(const std::vector<std::pair<std::string, std::string>> &fields)
{
	std::vector<std::pair<std::string_view, std::size_t>> keys;
	keys.reserve(fields.size());
	for (std::size_t i = 0; i < fields.size(); i++)
		keys.emplace_back(fields[i].first, i);
	std::sort(keys.begin(), keys.end());
	std::size_t first = fields.size();
	/* Sorted by index within a key: the least index that follows its own key
	 * is the first repeat in the text. */
	for (std::size_t i = 1; i < keys.size(); i++) {
		if (keys[i].first == keys[i - 1].first)
			first = std::min(first, keys[i].second);
	}
	return first;
}

} /* namespace */

bool parse_number(const std::string &text, double *value)
{
	/* from_chars, not strtod: a decimal point whatever setlocale() chose. */
	const char *begin = text.data();
	const char *end = begin + text.size();
	while (begin < end && std::isspace(static_cast<unsigned char>(*begin)))
		begin++;
	if (end - begin > 1 && *begin == '+' && begin[1] != '-')
		begin++;
	double v = 0.0;
	const auto r = std::from_chars(begin, end, v);
	if (begin == end || r.ec != std::errc() || r.ptr != end || !std::isfinite(v))
		return false;
	*value = v;
	return true;
}

bool parse_spec_list(const std::string &text, std::vector<SpecTerm> *terms,
		     std::string *error)
{
	std::vector<SpecTerm> out;

	for (const std::string &raw : split(text, ';')) {
		std::string term_text = trim(raw);
		if (term_text.empty())
			continue;

		std::vector<std::string> parts = split(term_text, ',');
		SpecTerm term;
		term.name = trim(parts[0]);
		if (!is_identifier(term.name)) {
			*error = "\"" + text_excerpt(term_text) +
				 "\": expected a name first, as in \"name,key=value\"";
			return false;
		}
		term.fields.reserve(parts.size() - 1);
		for (std::size_t i = 1; i < parts.size(); i++) {
			std::string field = trim(parts[i]);
			std::size_t eq = field.find('=');
			std::string key = eq == std::string::npos ? field : trim(field.substr(0, eq));
			if (eq == std::string::npos || !is_identifier(key)) {
				*error = "\"" + text_excerpt(field) + "\" in \"" + text_excerpt(term_text) +
					 "\": expected key=value";
				return false;
			}
			term.fields.emplace_back(key, strip_type_cast(trim(field.substr(eq + 1))));
		}
		const std::size_t repeat = first_repeated_key(term.fields);
		if (repeat < term.fields.size()) {
			*error = "\"" + text_excerpt(term.fields[repeat].first) + "\" given twice in \"" +
				 text_excerpt(term_text) + "\"";
			return false;
		}
		out.push_back(std::move(term));
	}

	*terms = std::move(out);
	return true;
}

SpecFieldReader::SpecFieldReader(const SpecTerm &term)
	: term_(term), used_(term.fields.size(), false)
{
}

const std::string *SpecFieldReader::find(const char *key)
{
	for (std::size_t i = 0; i < term_.fields.size(); i++) {
		if (term_.fields[i].first == key) {
			used_[i] = true;
			return &term_.fields[i].second;
		}
	}
	return nullptr;
}

bool SpecFieldReader::number(const char *key, double *value, double min_value,
			     double max_value, bool required, std::string *error)
{
	const std::string *text = find(key);
	if (!text) {
		if (required)
			*error = text_excerpt(term_.name) + ": missing " + key + "=";
		return !required;
	}

	double v = 0.0;
	if (!parse_number(*text, &v)) {
		*error = text_excerpt(term_.name) + ": " + key + "=" + text_excerpt(*text) +
			 " is not a number";
		return false;
	}
	if (v < min_value || v > max_value) {
		std::ostringstream s;
		s << text_excerpt(term_.name) << ": " << key << "=" << text_excerpt(*text) << " is outside ["
		  << min_value << ", " << max_value << "]";
		*error = s.str();
		return false;
	}
	*value = v;
	return true;
}

bool SpecFieldReader::word(const char *key, std::string *value,
			   const std::vector<std::string> &allowed, std::string *error)
{
	const std::string *text = find(key);
	if (!text)
		return true;
	if (std::find(allowed.begin(), allowed.end(), *text) == allowed.end()) {
		std::string list;
		for (const std::string &a : allowed)
			list += (list.empty() ? "" : "|") + a;
		*error = text_excerpt(term_.name) + ": " + key + "=" + text_excerpt(*text) +
			 " is not one of " + list;
		return false;
	}
	*value = *text;
	return true;
}

bool SpecFieldReader::all_used(std::string *error) const
{
	for (std::size_t i = 0; i < used_.size(); i++) {
		if (!used_[i]) {
			*error = text_excerpt(term_.name) + ": unknown field \"" +
				 text_excerpt(term_.fields[i].first) + "\"";
			return false;
		}
	}
	return true;
}

bool parse_single_spec(const std::string &text, const char *what, const char *usage,
		       SpecTerm *term, std::string *error)
{
	std::vector<SpecTerm> specs;
	if (!parse_spec_list(text, &specs, error))
		return false;
	if (specs.size() != 1) {
		*error = std::string(what) + " takes exactly one term: " + usage;
		return false;
	}
	*term = std::move(specs[0]);
	return true;
}

bool parse_none_or_term(
	const std::string &text, const char *what, const char *kind, const char *usage,
	const std::function<bool(const SpecTerm &, SpecFieldReader &, std::string *)> &read_fields,
	std::string *error)
{
	SpecTerm spec;
	if (!parse_single_spec(text, what, usage, &spec, error))
		return false;
	SpecFieldReader r(spec);
	if (spec.name == kind) {
		if (!read_fields(spec, r, error))
			return false;
	} else if (spec.name != "none") {
		*error = std::string("unknown ") + what + " \"" + text_excerpt(spec.name) + "\" (none, " +
			 kind + ")";
		return false;
	}
	return r.all_used(error);
}

} /* namespace autoexposure::sim */
