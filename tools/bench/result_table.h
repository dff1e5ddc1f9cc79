/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace autoexposure::bench {

/** One column of the results: a CSV header, and optionally a markdown one. */
struct Column {
	std::string key;   /**< CSV header, snake_case with the unit (exposure_us) */
	std::string title; /**< markdown header; empty: CSV only */
	/** Markdown text of a number; empty: printf "%.3g". */
	std::function<std::string(double)> format;
};

/**
 * Rows of named cells, written as CSV (every column, full precision) and as
 * a markdown table (the titled columns). Measures add their columns once and
 * fill them per row by key, so a new measure needs no change here.
 */
class ResultTable
{
public:
	/** Appends @p columns; a key already present is not added twice. */
	void add_columns(const std::vector<Column> &columns);

	/** Starts a new row; cells not set stay empty. */
	void begin_row();
	void set(const std::string &key, double value);
	void set(const std::string &key, const std::string &text);

	std::size_t rows() const { return rows_.size(); }
	/** Row @p row's number under @p key; NaN when unset, text or no such column. */
	double number(std::size_t row, const std::string &key) const;
	/** Row @p row's text under @p key; empty when unset, a number or no such column. */
	std::string text(std::size_t row, const std::string &key) const;

	/** False with a reason in *error when @p path cannot be written. */
	bool write_csv(const std::string &path, std::string *error) const;
	void write_markdown(std::FILE *out) const;

	/**
	 * A markdown table of the mean of @p value_key per (@p row_key, @p col_key)
	 * pair, rows and columns in order of first appearance (the thesis' Table 4.2
	 * layout: scenes × methods).
	 */
	void write_pivot(std::FILE *out, const std::string &row_key, const std::string &col_key,
			 const std::string &value_key) const;

private:
	struct Cell {
		bool set = false;
		bool is_number = false;
		double number = 0.0;
		std::string text;
	};

	int index_of(const std::string &key) const;
	Cell &cell(const std::string &key);

	std::vector<Column> columns_;
	std::vector<std::vector<Cell>> rows_;
};

/** @p s as one CSV field: quoted when it holds a comma, quote or newline. */
std::string csv_quoted(const std::string &s);
/** @p v as the CSV has it: %.6g, empty for NaN, inf / -inf. */
std::string csv_number(double v);

/** printf-style markdown formatter for Column::format. */
std::function<std::string(double)> printf_format(const char *format);

} /* namespace autoexposure::bench */
