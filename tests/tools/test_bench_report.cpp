/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * The report's bar-chart helper (tools/bench/report.h): BarChart::from_table
 * takes the mean per case × method over the rows where the value is a
 * number, and write_bar_chart writes the CSV and gnuplot script the report
 * draws, or refuses a chart whose shape does not match its labels.
 * Report::command_line names a path relative to the report's folder or by
 * its name alone, whatever folder the report, the working directory and the
 * arguments are in (shallow or deep, under TMPDIR or not).
 */
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "bench/report.h"
#include "bench/result_table.h"
#include "tool_files.h"

namespace {

using autoexposure::bench::BarChart;
using autoexposure::bench::Plotter;
using autoexposure::bench::Report;
using autoexposure::bench::ResultTable;

using tool_test::read_file;

std::string temp_dir()
{
	return tool_test::temp_dir("bench-report-");
}

ResultTable table_of_runs()
{
	ResultTable t;
	t.add_columns({{"scene", "scene", {}}, {"algorithm", "", {}}, {"v", "", {}}, {"e", "", {}}});
	auto row = [&](const char *scene, const char *algorithm, double v, double e) {
		t.begin_row();
		t.set("scene", scene);
		t.set("algorithm", algorithm);
		if (!std::isnan(v))
			t.set("v", v);
		if (!std::isnan(e))
			t.set("e", e);
	};
	const double nan = std::nan("");
	row("A", "mean", 1.0, 0.5);
	row("A", "mean", 3.0, nan);  /* a run without an error: the mean of the others */
	row("A", "gamma", 2.0, 0.25);
	row("B", "gamma", nan, 9.0); /* no value: not counted, its error neither */
	row("B", "mean", 4.0, 1.0);
	row("C", "gamma", nan, nan); /* a case without any value is left out */
	return t;
}

TEST(BenchBarChart, FromTableMeansPerCaseAndMethod)
{
	const BarChart c = BarChart::from_table(table_of_runs(), "scene", "algorithm", "v", "e");
	ASSERT_EQ(c.cases, (std::vector<std::string>{"A", "B"}));
	ASSERT_EQ(c.methods, (std::vector<std::string>{"mean", "gamma"}));
	ASSERT_EQ(c.values.size(), 2u);
	ASSERT_EQ(c.errors.size(), 2u);
	EXPECT_DOUBLE_EQ(c.values[0][0], 2.0);  /* (1 + 3) / 2 */
	EXPECT_DOUBLE_EQ(c.values[0][1], 2.0);
	EXPECT_DOUBLE_EQ(c.values[1][0], 4.0);
	EXPECT_TRUE(std::isnan(c.values[1][1]));
	EXPECT_DOUBLE_EQ(c.errors[0][0], 0.5);  /* only one run had one */
	EXPECT_DOUBLE_EQ(c.errors[0][1], 0.25);
	EXPECT_DOUBLE_EQ(c.errors[1][0], 1.0);
	EXPECT_TRUE(std::isnan(c.errors[1][1]));

	const BarChart plain = BarChart::from_table(table_of_runs(), "scene", "algorithm", "v");
	EXPECT_TRUE(plain.errors.empty());
	ASSERT_EQ(plain.values.size(), 2u);
	EXPECT_EQ(plain.values[0], c.values[0]);
	EXPECT_DOUBLE_EQ(plain.values[1][0], 4.0);
}

TEST(BenchBarChart, WritesCsvAndScript)
{
	const std::string dir = temp_dir();
	ASSERT_FALSE(dir.empty());
	BarChart c = BarChart::from_table(table_of_runs(), "scene", "algorithm", "v", "e");
	c.name = "bars";
	c.title = "a title";
	c.y_label = "value (units)";
	c.y_max = 5.0;
	Plotter plotter;
	plotter.terminal = "png";
	std::string error;
	ASSERT_TRUE(autoexposure::bench::write_bar_chart(dir, c, plotter, {"#112233"}, &error))
		<< error;
	/* No value: an empty cell; no error: 0, or gnuplot drops the bar's row. */
	EXPECT_EQ(read_file(dir + "/bars.csv"), "case,mean,mean error,gamma,gamma error\n"
						"A,2,0.5,2,0.25\n"
						"B,4,1,,0\n");
	const std::string gp = read_file(dir + "/bars.gp");
	EXPECT_NE(gp.find("set output 'bars.png'"), std::string::npos) << gp;
	EXPECT_NE(gp.find("set title 'a title'"), std::string::npos) << gp;
	EXPECT_NE(gp.find("set ylabel 'value (units)'"), std::string::npos) << gp;
	EXPECT_NE(gp.find("set yrange [0:5]"), std::string::npos) << gp;
	EXPECT_NE(gp.find("set style histogram errorbars"), std::string::npos) << gp;
	/* Given colour first, the palette for the rest; both methods in the key. */
	EXPECT_NE(gp.find("plot 'bars.csv' using 2:3:xtic(1) lc rgb '#112233' title 'mean'"),
		  std::string::npos)
		<< gp;
	EXPECT_NE(gp.find("'' using 4:5 lc rgb '#D55E00' title 'gamma'"), std::string::npos) << gp;
}

TEST(BenchBarChart, RefusesAMisshapenChart)
{
	const std::string dir = temp_dir();
	ASSERT_FALSE(dir.empty());
	BarChart c;
	c.name = "bad";
	c.cases = {"A", "B"};
	c.methods = {"m"};
	c.values = {{1.0}};
	std::string error;
	EXPECT_FALSE(autoexposure::bench::write_bar_chart(dir, c, Plotter(), {}, &error));
	EXPECT_NE(error.find("bar chart 'bad'"), std::string::npos) << error;
	EXPECT_NE(error.find("2 cases × 1 methods"), std::string::npos) << error;
	EXPECT_FALSE(std::ifstream(dir + "/bad.csv").good());
}

std::string command_line(std::vector<std::string> args, const std::string &report)
{
	std::vector<char *> argv;
	for (std::string &a : args)
		argv.push_back(a.data());
	return Report::command_line(static_cast<int>(argv.size()), argv.data(), report);
}

TEST(BenchCommandLine, NamesPathsRelativeToTheReportAtAnyDepth)
{
	/* The old rule (relative to the working directory when at most two
	 * levels up) named "tmp/ae-bench-X" from a checkout at depth two. */
	for (const std::string base : {"/t", "/t/ae-bench-X", "/a/b/c/d/e/f/g/h/ae-bench-X"}) {
		SCOPED_TRACE("base '" + base + "'");
		const std::string report = base + "/report";
		const std::string line = command_line(
			{"/x/clone/build/tools/ae-bench", "--quick", "--csv", base + "/bench.csv",
			 "--md=" + report + "/tables.md", "--scene", "stack:" + base + "/stack/",
			 "--scene", "/usr/share/data/desk.exr", "--scene", "builtin:default",
			 "--scene", "../shared/data/x.exr", "--trace", "/a/../b/./trace.csv",
			 "--report", report + "/"},
			report);
		EXPECT_EQ(line, "ae-bench --quick --csv ../bench.csv --md=tables.md --scene stack:../stack "
				"--scene '<...>/desk.exr' --scene builtin:default --scene "
				"../shared/data/x.exr --trace '<...>/trace.csv' --report .");
	}
	/* A report folder given relative to the working directory, and a path
	 * two levels above it (the parent of its parent: not shown). */
	const std::filesystem::path cwd = std::filesystem::current_path();
	EXPECT_EQ(command_line({"ae-bench", "--csv", cwd / "out/run/bench.csv", "--trace",
				cwd / "out/trace.csv", "--report", cwd / "out/run/report"},
			       "out/run/report"),
		  "ae-bench --csv ../bench.csv --trace '<...>/trace.csv' --report .");
	/* The root as the parent of the report's folder. */
	EXPECT_EQ(command_line({"ae-bench", "--report", "/report", "--csv", "/bench.csv"}, "/report"),
		  "ae-bench --report . --csv ../bench.csv");
}

} /* namespace */
