/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "result_table.h"

#include <cmath>
#include <stdexcept>

namespace autoexposure::bench {

std::string csv_quoted(const std::string &s)
{
	if (s.find_first_of(",\"\n") == std::string::npos)
		return s;
	std::string q = "\"";
	for (char c : s) {
		if (c == '"')
			q += '"';
		q += c;
	}
	return q + "\"";
}

std::string csv_number(double v)
{
	if (!std::isfinite(v))
		return std::isnan(v) ? "" : (v > 0 ? "inf" : "-inf");
	char buf[32];
	std::snprintf(buf, sizeof(buf), "%.6g", v);
	return buf;
}

std::function<std::string(double)> printf_format(const char *format)
{
	return [format](double v) {
		char buf[64];
		std::snprintf(buf, sizeof(buf), format, v);
		return std::string(buf);
	};
}

void ResultTable::add_columns(const std::vector<Column> &columns)
{
	for (const Column &c : columns)
		if (index_of(c.key) < 0)
			columns_.push_back(c);
	for (std::vector<Cell> &row : rows_)
		row.resize(columns_.size());
}

void ResultTable::begin_row()
{
	rows_.emplace_back(columns_.size());
}

int ResultTable::index_of(const std::string &key) const
{
	for (std::size_t i = 0; i < columns_.size(); i++)
		if (columns_[i].key == key)
			return static_cast<int>(i);
	return -1;
}

ResultTable::Cell &ResultTable::cell(const std::string &key)
{
	const int i = index_of(key);
	/* A measure filling a column it did not declare is a programming error. */
	if (i < 0 || rows_.empty())
		throw std::logic_error("ResultTable: no column '" + key + "' or no row");
	return rows_.back()[static_cast<std::size_t>(i)];
}

void ResultTable::set(const std::string &key, double value)
{
	Cell &c = cell(key);
	c.set = true;
	c.is_number = true;
	c.number = value;
}

void ResultTable::set(const std::string &key, const std::string &text)
{
	Cell &c = cell(key);
	c.set = true;
	c.is_number = false;
	c.text = text;
}

double ResultTable::number(std::size_t row, const std::string &key) const
{
	const int i = index_of(key);
	if (i < 0 || row >= rows_.size())
		return std::nan("");
	const Cell &c = rows_[row][static_cast<std::size_t>(i)];
	return c.set && c.is_number ? c.number : std::nan("");
}

std::string ResultTable::text(std::size_t row, const std::string &key) const
{
	const int i = index_of(key);
	if (i < 0 || row >= rows_.size())
		return {};
	const Cell &c = rows_[row][static_cast<std::size_t>(i)];
	return c.set && !c.is_number ? c.text : std::string();
}

bool ResultTable::write_csv(const std::string &path, std::string *error) const
{
	std::FILE *f = std::fopen(path.c_str(), "w");
	if (!f) {
		*error = "cannot write " + path;
		return false;
	}
	for (std::size_t i = 0; i < columns_.size(); i++)
		std::fprintf(f, "%s%s", i ? "," : "", csv_quoted(columns_[i].key).c_str());
	std::fprintf(f, "\n");
	for (const std::vector<Cell> &row : rows_) {
		for (std::size_t i = 0; i < row.size(); i++) {
			const Cell &c = row[i];
			const std::string text = !c.set ? "" : c.is_number ? csv_number(c.number)
									: csv_quoted(c.text);
			std::fprintf(f, "%s%s", i ? "," : "", text.c_str());
		}
		std::fprintf(f, "\n");
	}
	const bool ok = std::fclose(f) == 0;
	if (!ok)
		*error = "cannot write " + path;
	return ok;
}

void ResultTable::write_markdown(std::FILE *out) const
{
	std::vector<std::size_t> shown;
	for (std::size_t i = 0; i < columns_.size(); i++)
		if (!columns_[i].title.empty())
			shown.push_back(i);
	std::fprintf(out, "|");
	for (std::size_t i : shown)
		std::fprintf(out, " %s |", columns_[i].title.c_str());
	std::fprintf(out, "\n|");
	/* Text columns left, numbers right, as the first row has them. */
	for (std::size_t i : shown)
		std::fprintf(out, "%s", !rows_.empty() && rows_[0][i].set && !rows_[0][i].is_number
						? "---|" : "---:|");
	std::fprintf(out, "\n");
	for (const std::vector<Cell> &row : rows_) {
		std::fprintf(out, "|");
		for (std::size_t i : shown) {
			const Cell &c = row[i];
			std::string text;
			if (c.set && c.is_number && std::isnan(c.number))
				text = ""; /* not measured, as in the CSV */
			else if (c.set && c.is_number)
				text = columns_[i].format ? columns_[i].format(c.number)
							  : printf_format("%.3g")(c.number);
			else if (c.set)
				text = c.text;
			std::fprintf(out, " %s |", text.c_str());
		}
		std::fprintf(out, "\n");
	}
}

void ResultTable::write_pivot(std::FILE *out, const std::string &row_key,
			      const std::string &col_key, const std::string &value_key) const
{
	const int ri = index_of(row_key), ci = index_of(col_key), vi = index_of(value_key);
	if (ri < 0 || ci < 0 || vi < 0)
		return;
	std::vector<std::string> row_names, col_names;
	auto position = [](std::vector<std::string> *names, const std::string &name) {
		for (std::size_t i = 0; i < names->size(); i++)
			if ((*names)[i] == name)
				return i;
		names->push_back(name);
		return names->size() - 1;
	};
	struct Sum {
		double total = 0.0;
		int count = 0;
	};
	std::vector<std::vector<Sum>> sums;
	for (const std::vector<Cell> &row : rows_) {
		const Cell &v = row[static_cast<std::size_t>(vi)];
		if (!v.set || !v.is_number || std::isnan(v.number))
			continue;
		const std::size_t r = position(&row_names, row[static_cast<std::size_t>(ri)].text);
		const std::size_t c = position(&col_names, row[static_cast<std::size_t>(ci)].text);
		sums.resize(row_names.size());
		for (std::vector<Sum> &s : sums)
			s.resize(col_names.size());
		sums[r][c].total += v.number;
		sums[r][c].count++;
	}
	const Column &column = columns_[static_cast<std::size_t>(vi)];
	std::fprintf(out, "| %s |", columns_[static_cast<std::size_t>(ri)].title.c_str());
	for (const std::string &name : col_names)
		std::fprintf(out, " %s |", name.c_str());
	std::fprintf(out, "\n|---|");
	for (std::size_t c = 0; c < col_names.size(); c++)
		std::fprintf(out, "---:|");
	std::fprintf(out, "\n");
	for (std::size_t r = 0; r < row_names.size(); r++) {
		std::fprintf(out, "| %s |", row_names[r].c_str());
		for (const Sum &s : sums[r]) {
			const double mean = s.count ? s.total / s.count : std::nan("");
			std::fprintf(out, " %s |", !s.count ? "" : column.format
						  ? column.format(mean).c_str()
						  : printf_format("%.3g")(mean).c_str());
		}
		std::fprintf(out, "\n");
	}
}

} /* namespace autoexposure::bench */
