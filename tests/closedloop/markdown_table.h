/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <utility>
#include <vector>

/* A markdown table a closed-loop test fills case by case, printed once every case has run. */
class MarkdownTable : public ::testing::Environment
{
public:
	/* @header: the header row and its separator row, without a trailing newline. */
	explicit MarkdownTable(std::string header) : header_(std::move(header)) {}

	void add_row(const std::string &row) { rows_.push_back(row); }

	void TearDown() override
	{
		if (rows_.empty())
			return;
		std::printf("\n%s\n", header_.c_str());
		for (const std::string &row : rows_)
			std::printf("%s\n", row.c_str());
		std::fflush(stdout);
	}

private:
	std::string header_;
	std::vector<std::string> rows_;
};

/* A table registered with Google Test, which owns it. */
inline MarkdownTable *add_markdown_table(const char *header)
{
	auto *table = new MarkdownTable(header);
	::testing::AddGlobalTestEnvironment(table);
	return table;
}
