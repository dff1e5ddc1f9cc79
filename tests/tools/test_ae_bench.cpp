/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * ae-bench as a user runs it (the program's path is the first argument):
 * --quick on builtin:default for two algorithms writes one CSV row per run
 * with the documented columns, the oracle is at least as good as what the
 * loop reached, features are found and times measured; two runs with the
 * same seed agree on everything but the times; bad arguments and missing
 * scenes fail with a readable message; a real HDR scene runs when the
 * shared data is there; an exposure stack runs in nearest mode, a bad one
 * fails with the loader's reason. Under pan motion and on a stack-seq the
 * KLT columns are filled and consistent; --report (quick: under 60 s)
 * writes report.md whose every figure, the KLT and detection-ratio bars
 * among them, is a PNG OpenCV decodes, and without gnuplot
 * (AE_BENCH_GNUPLOT naming a program that does not exist) the CSV, the
 * scripts and how to plot them. --case / --paper-cases write Table I's
 * rows and its N_cor figure; unknown cases and methods are bad arguments.
 */
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "tool_files.h"

namespace {

std::string g_ae_bench;
std::string g_ae_make_stack;

struct Result {
	int exit_code = -1;
	std::string stderr_text;
};

using tool_test::read_file;

std::string temp_dir()
{
	return tool_test::temp_dir("ae-bench-");
}

std::string shell_quoted(const std::string &s)
{
	std::string q = "'";
	for (char c : s)
		q += c == '\'' ? std::string("'\\''") : std::string(1, c);
	return q + "'";
}

/* Runs ae-bench with @p args (shell-quoted here), stdout discarded; @p env
 * is prefixed as NAME=value assignments; in @p cwd when given. */
Result run_bench(const std::vector<std::string> &args, const std::string &dir,
		 const std::string &env = "", const std::string &cwd = "")
{
	std::string cmd = (cwd.empty() ? "" : "cd " + shell_quoted(cwd) + " && ") + env +
			  (env.empty() ? "" : " ") + shell_quoted(g_ae_bench);
	for (const std::string &a : args)
		cmd += " " + shell_quoted(a);
	const std::string err = dir + "/stderr.txt";
	cmd += " >/dev/null 2>" + shell_quoted(err);
	Result r;
	const int status = std::system(cmd.c_str());
	r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
	r.stderr_text = read_file(err);
	return r;
}

/* A CSV without quoted commas (ae-bench's labels have none): header → column. */
struct Csv {
	std::vector<std::string> header;
	std::vector<std::vector<std::string>> rows;

	int column(const std::string &key) const
	{
		for (std::size_t i = 0; i < header.size(); i++)
			if (header[i] == key)
				return static_cast<int>(i);
		return -1;
	}
	std::string text(std::size_t row, const std::string &key) const
	{
		const int i = column(key);
		return i < 0 || static_cast<std::size_t>(i) >= rows[row].size() ? std::string()
										 : rows[row][i];
	}
	double number(std::size_t row, const std::string &key) const
	{
		const std::string t = text(row, key);
		return t.empty() ? std::nan("") : std::strtod(t.c_str(), nullptr);
	}
};

std::vector<std::string> split(const std::string &line)
{
	std::vector<std::string> cells;
	std::string cell;
	std::istringstream s(line);
	while (std::getline(s, cell, ','))
		cells.push_back(cell);
	if (!line.empty() && line.back() == ',')
		cells.emplace_back();
	return cells;
}

Csv read_csv(const std::string &path)
{
	Csv csv;
	std::ifstream f(path);
	std::string line;
	if (std::getline(f, line))
		csv.header = split(line);
	while (std::getline(f, line))
		if (!line.empty())
			csv.rows.push_back(split(line));
	return csv;
}

const char *const kColumns[] = {
	"scene", "algorithm", "start_ratio", "frames", "control_delay", "seed",
	"oracle_exposure_us", "oracle_gain_db", "oracle_metric", "converged_frame",
	"final_ratio", "overshoot_ev", "oscillation_percent", "mean_brightness",
	"fast", "shi_tomasi", "sift", "oracle_fast", "oracle_shi_tomasi", "oracle_sift",
	"process_median_us", "process_cpu_median_us",
};

/* The converged metric may exceed the oracle's only by the noise of other frames. */
constexpr double kEpsilon = 0.05;

TEST(AeBench, QuickRunWritesOneCheckedRowPerRun)
{
	const std::string dir = temp_dir();
	ASSERT_FALSE(dir.empty());
	const std::string csv_path = dir + "/bench.csv", md_path = dir + "/bench.md";
	const Result r = run_bench({"--quick", "--scene", "builtin:default", "--algorithms",
				    "gamma-linear,noise-aware", "--start-exposure-ratio", "0.01,100",
				    "--csv", csv_path, "--md", md_path},
				   dir);
	ASSERT_EQ(r.exit_code, 0) << r.stderr_text;

	const Csv csv = read_csv(csv_path);
	for (const char *key : kColumns)
		EXPECT_GE(csv.column(key), 0) << "no column " << key;
	ASSERT_EQ(csv.rows.size(), 4u) << "2 algorithms × 2 start ratios";

	std::map<std::string, int> runs;
	for (std::size_t i = 0; i < csv.rows.size(); i++) {
		SCOPED_TRACE("row " + std::to_string(i + 1));
		ASSERT_EQ(csv.rows[i].size(), csv.header.size());
		EXPECT_EQ(csv.text(i, "scene"), "builtin");
		runs[csv.text(i, "algorithm") + " " + csv.text(i, "start_ratio")]++;
		EXPECT_EQ(csv.number(i, "control_delay"), 3.0);

		const double oracle = csv.number(i, "oracle_metric");
		EXPECT_GT(oracle, 0.0);
		EXPECT_GT(csv.number(i, "oracle_exposure_us"), 10.0);
		EXPECT_LT(csv.number(i, "oracle_exposure_us"), 1.0e6);
		/* final_ratio = converged metric / oracle. */
		const double converged_metric = csv.number(i, "final_ratio") * oracle;
		EXPECT_GE(oracle, converged_metric * (1.0 - kEpsilon));
		const double converged = csv.number(i, "converged_frame");
		EXPECT_GE(converged, -1.0);
		EXPECT_LT(converged, csv.number(i, "frames"));
		EXPECT_GE(csv.number(i, "overshoot_ev"), 0.0);
		EXPECT_GE(csv.number(i, "oscillation_percent"), 0.0);
		EXPECT_GT(csv.number(i, "mean_brightness"), 0.0);
		EXPECT_LT(csv.number(i, "mean_brightness"), 1.0);
		for (const char *key : {"fast", "shi_tomasi", "sift", "oracle_fast",
					"oracle_shi_tomasi", "oracle_sift"})
			EXPECT_GT(csv.number(i, key), 0.0) << key;
		EXPECT_GT(csv.number(i, "process_median_us"), 0.0);
		EXPECT_GT(csv.number(i, "process_cpu_median_us"), 0.0);
	}
	EXPECT_EQ(runs.size(), 4u) << "each algorithm from each start, once";

	/* The run table first, then one scene × algorithm table per detector. */
	const std::string md = read_file(md_path);
	EXPECT_EQ(md.rfind("| scene | algorithm |", 0), 0u) << md;
	const std::string runs_md = md.substr(0, md.find("\n\n"));
	int md_rows = 0;
	for (std::size_t p = runs_md.find("\n| builtin |"); p != std::string::npos;
	     p = runs_md.find("\n| builtin |", p + 1))
		md_rows++;
	EXPECT_EQ(md_rows, 4) << md;
	for (const char *detector : {"FAST", "Shi-Tomasi", "SIFT"})
		EXPECT_NE(md.find(std::string("\n") + detector + " features of the final frames"),
			  std::string::npos)
			<< detector;
	EXPECT_NE(md.find("| scene | gamma-linear | noise-aware |"), std::string::npos) << md;
}

TEST(AeBench, SameSeedSameResultsButTimes)
{
	const std::string dir = temp_dir();
	ASSERT_FALSE(dir.empty());
	std::vector<Csv> runs;
	for (const char *name : {"/a.csv", "/b.csv"}) {
		const Result r = run_bench({"--quick", "--frames", "25", "--algorithms", "mean",
					    "--seed", "5", "--csv", dir + name},
					   dir);
		ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
		runs.push_back(read_csv(dir + name));
	}
	ASSERT_EQ(runs[0].rows.size(), 2u);
	ASSERT_EQ(runs[0].header, runs[1].header);
	ASSERT_EQ(runs[0].rows.size(), runs[1].rows.size());
	for (std::size_t i = 0; i < runs[0].rows.size(); i++) {
		for (const std::string &key : runs[0].header) {
			if (key.rfind("process_", 0) == 0)
				continue; /* times differ from run to run */
			EXPECT_EQ(runs[0].text(i, key), runs[1].text(i, key)) << key;
		}
	}
}

TEST(AeBench, UnknownAlgorithmIsABadArgument)
{
	const std::string dir = temp_dir();
	ASSERT_FALSE(dir.empty());
	const Result r = run_bench({"--quick", "--algorithms", "gamma-linear,no-such-method",
				    "--csv", dir + "/x.csv"},
				   dir);
	EXPECT_EQ(r.exit_code, 2);
	EXPECT_NE(r.stderr_text.find("unknown algorithm 'no-such-method'"), std::string::npos)
		<< r.stderr_text;
	EXPECT_NE(r.stderr_text.find("usage: ae-bench"), std::string::npos) << r.stderr_text;
	EXPECT_FALSE(std::ifstream(dir + "/x.csv").good()) << "no CSV on bad usage";
}

TEST(AeBench, MissingSceneFileFailsBeforeAnyRun)
{
	const std::string dir = temp_dir();
	ASSERT_FALSE(dir.empty());
	const std::string missing = dir + "/no-such-scene.exr";
	const Result r = run_bench({"--quick", "--scene", "builtin:default", "--scene", missing,
				    "--csv", dir + "/x.csv"},
				   dir);
	EXPECT_NE(r.exit_code, 0);
	EXPECT_NE(r.stderr_text.find("cannot open scene '" + missing + "'"), std::string::npos)
		<< r.stderr_text;
	EXPECT_EQ(r.stderr_text.find("converged"), std::string::npos) << "a run started";
	EXPECT_FALSE(std::ifstream(dir + "/x.csv").good());
}

TEST(AeBench, BadValueIsABadArgument)
{
	const std::string dir = temp_dir();
	ASSERT_FALSE(dir.empty());
	const Result r = run_bench({"--start-exposure-ratio", "0.01,-3"}, dir);
	EXPECT_EQ(r.exit_code, 2);
	EXPECT_NE(r.stderr_text.find("bad value '0.01,-3' for --start-exposure-ratio"),
		  std::string::npos)
		<< r.stderr_text;
}

/* With a tag in the scene: detection ratio and the smallest tag; detection-focus
 * meters the tag the detector found (the thesis' drone experiment, small). */
TEST(AeBench, TargetAddsDetectionColumns)
{
	const std::string dir = temp_dir();
	ASSERT_FALSE(dir.empty());
	const std::string csv_path = dir + "/tag.csv", md_path = dir + "/tag.md";
	const Result r = run_bench({"--quick", "--algorithms", "mean,detection-focus",
				    "--start-exposure-ratio", "1", "--frames", "30", "--target",
				    "tag,size=0.4", "--csv", csv_path, "--md", md_path},
				   dir);
	ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
	const Csv csv = read_csv(csv_path);
	ASSERT_EQ(csv.rows.size(), 2u);
	for (std::size_t i = 0; i < csv.rows.size(); i++) {
		SCOPED_TRACE(csv.text(i, "algorithm"));
		EXPECT_EQ(csv.number(i, "tag_frames_in_view"), 30.0);
		const double ratio = csv.number(i, "detection_ratio");
		EXPECT_GE(ratio, 0.5); /* a large, plainly lit tag */
		EXPECT_LE(ratio, 1.0);
		EXPECT_EQ(ratio, csv.number(i, "tag_frames_detected") / 30.0);
		/* The pattern is 0.4 × 240 = 96 px, its outline 8/10 of that: 76.8² px². */
		EXPECT_NEAR(csv.number(i, "smallest_detected_tag_px2"), 76.8 * 76.8, 0.02 * 76.8 * 76.8);
	}
	EXPECT_NE(read_file(md_path).find("Detection ratio"), std::string::npos);

	const Result bad = run_bench({"--quick", "--target", "tag,id=-4"}, dir);
	EXPECT_EQ(bad.exit_code, 2);
	EXPECT_NE(bad.stderr_text.find("--target"), std::string::npos) << bad.stderr_text;
	const Result bad_light = run_bench({"--quick", "--illumination", "dusk"}, dir);
	EXPECT_EQ(bad_light.exit_code, 2);
}

TEST(AeBench, RealHdrScene)
{
	const char *data = std::getenv("AE_SHARED_DATA");
	if (!data)
		GTEST_SKIP() << "AE_SHARED_DATA is not set: no real HDR scenes";
	const std::string scene = std::string(data) + "/hdr/openexr/ScanLines/Desk.exr";
	if (!std::ifstream(scene).good())
		GTEST_SKIP() << scene << " is absent (the shared data folder is not beside the project)";
	const std::string dir = temp_dir();
	ASSERT_FALSE(dir.empty());
	const Result r = run_bench({"--quick", "--scene", scene, "--algorithms", "gamma-linear",
				    "--start-exposure-ratio", "100", "--csv", dir + "/desk.csv"},
				   dir);
	ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
	const Csv csv = read_csv(dir + "/desk.csv");
	ASSERT_EQ(csv.rows.size(), 1u);
	EXPECT_EQ(csv.text(0, "scene"), "Desk");
	EXPECT_GT(csv.number(0, "oracle_metric"), 0.0);
	EXPECT_GT(csv.number(0, "sift"), 0.0);
}

/*
 * An exposure stack rendered by ae-make-stack (third argument): in nearest
 * mode the runs start from its darkest and brightest image, the oracle is
 * one of its images, and, the images being noise-free replays, no run beats
 * the oracle's gradient metric.
 */
TEST(AeBench, ExposureStackInNearestMode)
{
	if (g_ae_make_stack.empty())
		GTEST_SKIP() << "no ae-make-stack given";
	const std::string dir = temp_dir();
	ASSERT_FALSE(dir.empty());
	const std::string exposures = "0.0001,0.0002,0.0004,0.0008,0.0016,0.0032,0.0064,0.0128,"
				      "0.0256,0.0512,0.1024,0.2048";
	const std::string make = shell_quoted(g_ae_make_stack) + " --scene builtin:default --out " +
				 shell_quoted(dir + "/stack") + " --width 320 --height 240" +
				 " --exposures " + exposures + " 2>/dev/null";
	ASSERT_EQ(std::system(make.c_str()), 0) << make;
	const std::string csv_path = dir + "/bench.csv";
	const Result r = run_bench({"--quick", "--scene", "stack:" + dir + "/stack", "--algorithms",
				    "gamma-linear,mean", "--csv", csv_path},
				   dir);
	ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
	const Csv csv = read_csv(csv_path);
	ASSERT_EQ(csv.rows.size(), 4u) << "2 algorithms × (darkest, brightest)";
	for (std::size_t i = 0; i < csv.rows.size(); i++) {
		SCOPED_TRACE("row " + std::to_string(i + 1));
		EXPECT_EQ(csv.text(i, "scene"), "stack nearest");
		EXPECT_EQ(csv.text(i, "start_label"), i % 2 ? "brightest" : "darkest");
		/* start_ratio: the start image over the oracle's, 100 µs or 204.8 ms. */
		const double start_us = (i % 2 ? 204800.0 : 100.0);
		EXPECT_NEAR(csv.number(i, "start_ratio") * csv.number(i, "oracle_exposure_us"),
			    start_us, 1e-4 * start_us); /* 6 significant digits */
		const double oracle_us = csv.number(i, "oracle_exposure_us");
		const double steps = std::log2(oracle_us / 100.0);
		EXPECT_NEAR(steps, std::round(steps), 1e-9) << oracle_us << " us is no image of the stack";
		EXPECT_EQ(csv.number(i, "oracle_gain_db"), 0.0);
		if (csv.text(i, "algorithm") == "gamma-linear") {
			EXPECT_LE(csv.number(i, "final_ratio"), 1.0 + 1e-9);
		}
		EXPECT_GT(csv.number(i, "fast"), 0.0);
	}
	std::system(("rm -rf " + shell_quoted(dir)).c_str());
}

/* The quick pan run of the report and KLT tests. */
std::vector<std::string> pan_args(const std::string &dir)
{
	return {"--quick", "--scene", "builtin:default", "--algorithms", "mean,gamma-linear",
		"--motion", "none", "--motion", "pan,speed=3", "--csv", dir + "/bench.csv",
		"--report", dir + "/report"};
}

/* The files report.md shows as images: ![alt](FILE). */
std::vector<std::string> figures_of(const std::string &md)
{
	std::vector<std::string> files;
	const std::regex image(R"(!\[[^\]]*\]\(([^)]+)\))");
	for (auto it = std::sregex_iterator(md.begin(), md.end(), image);
	     it != std::sregex_iterator(); ++it)
		files.push_back((*it)[1]);
	return files;
}

/* A PNG by its signature that OpenCV decodes to a non-empty image. */
void expect_valid_png(const std::string &path)
{
	SCOPED_TRACE(path);
	const std::string bytes = read_file(path);
	ASSERT_GT(bytes.size(), 8u) << "missing or empty";
	EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
	const cv::Mat image = cv::imread(path, cv::IMREAD_UNCHANGED);
	ASSERT_FALSE(image.empty()) << "OpenCV cannot decode it";
	EXPECT_GT(image.cols, 0);
	EXPECT_GT(image.rows, 0);
}

/* Every gnuplot script of a report drew its PNG, and that PNG is valid. */
void expect_every_script_drawn(const std::string &report)
{
	int scripts = 0;
	for (const auto &entry : std::filesystem::directory_iterator(report)) {
		if (entry.path().extension() != ".gp")
			continue;
		scripts++;
		std::filesystem::path png = entry.path();
		png.replace_extension(".png");
		expect_valid_png(png.string());
	}
	EXPECT_GT(scripts, 0) << "no gnuplot scripts in " << report;
}

bool have_gnuplot()
{
	return std::system("gnuplot -e 'set terminal png' >/dev/null 2>&1") == 0;
}

TEST(AeBench, PanRunFillsConsistentKltColumns)
{
	const std::string dir = temp_dir();
	ASSERT_FALSE(dir.empty());
	const Result r = run_bench(pan_args(dir), dir, "AE_BENCH_GNUPLOT=none");
	ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
	const Csv csv = read_csv(dir + "/bench.csv");
	for (const char *key : {"klt_tracked_mean", "klt_tracked_sd", "klt_inliers_mean",
				"klt_inliers_sd", "klt_pairs", "klt_window"})
		ASSERT_GE(csv.column(key), 0) << "no column " << key;
	ASSERT_EQ(csv.rows.size(), 8u) << "2 motions × 2 algorithms × 2 start ratios";
	int panned = 0;
	for (std::size_t i = 0; i < csv.rows.size(); i++) {
		SCOPED_TRACE(csv.text(i, "scene") + " " + csv.text(i, "algorithm") + " " +
			     csv.text(i, "start_ratio"));
		const double tracked = csv.number(i, "klt_tracked_mean");
		const double inliers = csv.number(i, "klt_inliers_mean");
		if (csv.text(i, "scene") == "builtin") {
			/* A still camera does not track. */
			EXPECT_EQ(csv.text(i, "klt_window"), "still");
			EXPECT_TRUE(std::isnan(tracked));
			continue;
		}
		EXPECT_EQ(csv.text(i, "scene"), "builtin pan speed=3");
		panned++;
		const std::string window = csv.text(i, "klt_window");
		EXPECT_TRUE(window == "converged" || window == "final") << window;
		const double pairs = csv.number(i, "klt_pairs");
		EXPECT_GE(pairs, 1.0);
		EXPECT_LT(pairs, csv.number(i, "frames"));
		if (window == "converged") {
			EXPECT_EQ(pairs, csv.number(i, "frames") - 1 - csv.number(i, "converged_frame"));
		}
		EXPECT_GE(tracked, 0.0);
		EXPECT_LE(inliers, tracked);
		/* The builtin room has corners enough, and a pan is one homography. */
		EXPECT_GT(inliers, 20.0);
		EXPECT_GT(inliers, 0.8 * tracked);
		EXPECT_GE(csv.number(i, "klt_tracked_sd"), 0.0);
		EXPECT_GE(csv.number(i, "klt_inliers_sd"), 0.0);
	}
	EXPECT_EQ(panned, 4);
}

TEST(AeBench, BadMotionIsABadArgument)
{
	const std::string dir = temp_dir();
	ASSERT_FALSE(dir.empty());
	const Result r = run_bench({"--quick", "--motion", "zoom"}, dir);
	EXPECT_EQ(r.exit_code, 2);
	EXPECT_NE(r.stderr_text.find("bad value 'zoom' for --motion"), std::string::npos)
		<< r.stderr_text;
}

TEST(AeBench, ReportFiguresAreValidPngs)
{
	if (!have_gnuplot())
		GTEST_SKIP() << "gnuplot is not installed (scripts/setup.sh installs gnuplot-nox)";
	const std::string dir = temp_dir();
	ASSERT_FALSE(dir.empty());
	const auto t0 = std::chrono::steady_clock::now();
	/* From the root: every folder is a few levels down, as from a shallow
	 * checkout, and report.md still names none of the test's folder. */
	const Result r = run_bench(pan_args(dir), dir, "", "/");
	const double seconds =
		std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
	ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
	/* Issue 7: quick mode, report and all, under 60 s on 2 cores (5–10 s loaded). */
	EXPECT_LT(seconds, 60.0);
	const std::string md = read_file(dir + "/report/report.md");
	ASSERT_FALSE(md.empty());
	EXPECT_EQ(md.find("No plots"), std::string::npos) << md;
	EXPECT_EQ(md.find(dir.substr(dir.find_last_of('/') + 1)), std::string::npos)
		<< "report.md names the folder's path";
	EXPECT_NE(md.find("--csv ../bench.csv"), std::string::npos) << "relative to the report";
	EXPECT_FALSE(std::regex_search(md, std::regex(R"((^|\s|\()/\w)")))
		<< "an absolute path in report.md";

	const std::vector<std::string> figures = figures_of(md);
	for (const char *expected :
	     {"klt.png", "builtin-trace.png", "builtin-sweep.png", "builtin-frames.png",
	      "builtin_pan_speed_3-trace.png", "builtin_pan_speed_3-sweep.png",
	      "builtin_pan_speed_3-frames.png"})
		EXPECT_NE(std::find(figures.begin(), figures.end(), expected), figures.end())
			<< expected << " not in report.md";
	for (const std::string &f : figures) {
		EXPECT_EQ(f.find('/'), std::string::npos) << f << ": not beside report.md";
		expect_valid_png(dir + "/report/" + f);
	}
	expect_every_script_drawn(dir + "/report");
	/* The tables are there: a row per run. */
	EXPECT_NE(md.find("| builtin pan speed=3 | gamma-linear | 100× |"), std::string::npos) << md;
}

TEST(AeBench, ReportWithoutGnuplotWritesCsvAndSaysHowToPlot)
{
	const std::string dir = temp_dir();
	ASSERT_FALSE(dir.empty());
	const Result r =
		run_bench(pan_args(dir), dir, "AE_BENCH_GNUPLOT=" + shell_quoted(dir + "/no-gnuplot"));
	ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
	const std::string report = dir + "/report/";
	const std::string md = read_file(report + "report.md");
	EXPECT_NE(md.find("**No plots**"), std::string::npos) << md;
	EXPECT_NE(md.find("run `gnuplot NAME.gp` in this folder"), std::string::npos) << md;
	for (const char *name : {"builtin-trace", "builtin-sweep", "builtin_pan_speed_3-trace",
				 "builtin_pan_speed_3-sweep", "klt"}) {
		SCOPED_TRACE(name);
		EXPECT_NE(md.find(std::string("`") + name + ".gp`"), std::string::npos) << md;
		EXPECT_FALSE(read_file(report + name + ".gp").empty());
		EXPECT_FALSE(std::ifstream(report + name + ".png").good()) << "drawn without gnuplot";
		const Csv csv = read_csv(report + name + ".csv");
		EXPECT_FALSE(csv.header.empty());
		EXPECT_FALSE(csv.rows.empty());
	}
	/* 40 frames, then an exposure and a metric column for each of the 4 runs. */
	const Csv trace = read_csv(report + "builtin_pan_speed_3-trace.csv");
	EXPECT_EQ(trace.rows.size(), 40u);
	EXPECT_EQ(trace.header.size(), 1u + 2u * 4u);
	EXPECT_EQ(read_csv(report + "runs.csv").rows.size(), 8u);
	/* The contact sheets need no plotter. */
	const std::vector<std::string> figures = figures_of(md);
	EXPECT_EQ(figures.size(), 2u) << md;
	for (const std::string &f : figures)
		expect_valid_png(report + f);
}

/* Renders a stack with ae-make-stack (--sequence N: a stack-seq) into @p out. */
bool make_stack(const std::string &out, const std::string &extra)
{
	const std::string make = shell_quoted(g_ae_make_stack) + " --scene builtin:default --out " +
				 shell_quoted(out) + " --width 320 --height 240" + extra +
				 " >/dev/null 2>&1";
	return std::system(make.c_str()) == 0;
}

/*
 * KLT on a stack-seq: a bracketed pan rendered by ae-make-stack, replayed in
 * nearest mode, is tracked frame to frame like a panned radiance scene
 * (paper 002's Fig. 11a on real-image sequences); it runs still only (its
 * sub-folders are the motion), and the report draws its KLT bars.
 */
TEST(AeBench, StackSequenceIsTrackedFrameToFrame)
{
	if (g_ae_make_stack.empty())
		GTEST_SKIP() << "no ae-make-stack given";
	const std::string dir = temp_dir();
	ASSERT_FALSE(dir.empty());
	ASSERT_TRUE(make_stack(dir + "/seq", " --exposures 0.0005,0.001,0.002,0.004,0.008,0.016,"
					     "0.032,0.064 --sequence 12 --motion pan,speed=4"));
	const Result r = run_bench({"--quick", "--scene", "stack-seq:" + dir + "/seq", "--frames",
				    "12", "--algorithms", "mean,gamma-linear", "--motion", "none",
				    "--motion", "pan,speed=3", "--csv", dir + "/bench.csv",
				    "--report", dir + "/report"},
				   dir, "AE_BENCH_GNUPLOT=none");
	ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
	EXPECT_NE(r.stderr_text.find("run still only (not pan,speed=3)"), std::string::npos)
		<< r.stderr_text;
	const Csv csv = read_csv(dir + "/bench.csv");
	ASSERT_EQ(csv.rows.size(), 4u) << "2 algorithms × (darkest, brightest), no pan";
	for (std::size_t i = 0; i < csv.rows.size(); i++) {
		SCOPED_TRACE(csv.text(i, "algorithm") + " from " + csv.text(i, "start_label"));
		EXPECT_EQ(csv.text(i, "scene"), "seq nearest");
		const std::string window = csv.text(i, "klt_window");
		EXPECT_TRUE(window == "converged" || window == "final") << window;
		const double tracked = csv.number(i, "klt_tracked_mean");
		const double inliers = csv.number(i, "klt_inliers_mean");
		EXPECT_GE(csv.number(i, "klt_pairs"), 1.0);
		EXPECT_LE(csv.number(i, "klt_pairs"), 11.0) << "12 frames, 11 pairs";
		EXPECT_GT(inliers, 10.0) << "the room's corners, followed across the sub-folders";
		EXPECT_LE(inliers, tracked);
	}
	/* The bars, from the same numbers: the mean of the two starts per method. */
	const Csv klt = read_csv(dir + "/report/klt.csv");
	ASSERT_EQ(klt.rows.size(), 1u);
	EXPECT_EQ(klt.text(0, "case"), "seq nearest");
	for (const char *method : {"mean", "gamma-linear"}) {
		double sum = 0.0;
		for (std::size_t i = 0; i < csv.rows.size(); i++)
			if (csv.text(i, "algorithm") == method)
				sum += csv.number(i, "klt_inliers_mean");
		EXPECT_NEAR(klt.number(0, method), sum / 2.0, 1e-4 * sum) << method;
	}
	std::system(("rm -rf " + shell_quoted(dir)).c_str());
}

/*
 * A stack the loader refuses stops ae-bench before any run with the
 * loader's reason (the cases themselves are test_exposure_stack's).
 */
TEST(AeBench, BadStackFailsWithTheLoadersReason)
{
	if (g_ae_make_stack.empty())
		GTEST_SKIP() << "no ae-make-stack given";
	const std::string dir = temp_dir();
	ASSERT_FALSE(dir.empty());
	ASSERT_TRUE(make_stack(dir + "/stack", " --exposures 0.001,0.004"));
	{
		std::ofstream list(dir + "/stack/exposures.txt");
		list << "image00.png 0.001\nimage01.png 0.001\n";
	}
	const Result dup = run_bench({"--quick", "--scene", "stack:" + dir + "/stack"}, dir);
	EXPECT_EQ(dup.exit_code, 1);
	EXPECT_NE(dup.stderr_text.find("cannot open scene 'stack:" + dir + "/stack'"),
		  std::string::npos)
		<< dup.stderr_text;
	EXPECT_NE(dup.stderr_text.find("equals that of image00.png"), std::string::npos)
		<< dup.stderr_text;
	EXPECT_EQ(dup.stderr_text.find("converged"), std::string::npos) << "a run started";

	const Result empty = run_bench({"--quick", "--scene", "stack-seq:" + dir + "/stack"}, dir);
	EXPECT_EQ(empty.exit_code, 1);
	EXPECT_NE(empty.stderr_text.find("no numbered sub-folders"), std::string::npos)
		<< empty.stderr_text;

	/* A tag cannot be drawn into real images. */
	{
		std::ofstream list(dir + "/stack/exposures.txt");
		list << "image00.png 0.001\nimage01.png 0.004\n";
	}
	const Result tag = run_bench({"--quick", "--target", "tag,size=0.4", "--scene",
				      "stack:" + dir + "/stack"},
				     dir);
	EXPECT_EQ(tag.exit_code, 2);
	EXPECT_NE(tag.stderr_text.find("no tag is drawn"), std::string::npos) << tag.stderr_text;
	std::system(("rm -rf " + shell_quoted(dir)).c_str());
}

/*
 * --target applies to the scenes after it: the tagged scene is a case of
 * its own, detection-focus runs only there, and the report draws the
 * detection ratio per case and method from the runs' own column.
 */
TEST(AeBench, ReportDrawsTheDetectionRatio)
{
	if (!have_gnuplot())
		GTEST_SKIP() << "gnuplot is not installed (scripts/setup.sh installs gnuplot-nox)";
	const std::string dir = temp_dir();
	ASSERT_FALSE(dir.empty());
	const Result r = run_bench({"--quick", "--frames", "20", "--algorithms",
				    "mean,detection-focus", "--scene", "builtin:default",
				    "--target", "tag,size=0.4", "--scene", "builtin:default",
				    "--csv", dir + "/bench.csv", "--report", dir + "/report"},
				   dir);
	ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
	const Csv csv = read_csv(dir + "/bench.csv");
	ASSERT_EQ(csv.rows.size(), 6u) << "builtin: mean; builtin tag: both; 2 starts each";
	std::map<std::string, double> sum;
	for (std::size_t i = 0; i < csv.rows.size(); i++) {
		SCOPED_TRACE(csv.text(i, "scene") + " " + csv.text(i, "algorithm"));
		const bool tagged = csv.text(i, "scene") == "builtin tag";
		EXPECT_TRUE(tagged || csv.text(i, "scene") == "builtin");
		EXPECT_TRUE(tagged || csv.text(i, "algorithm") == "mean");
		EXPECT_EQ(std::isnan(csv.number(i, "detection_ratio")), !tagged);
		if (tagged)
			sum[csv.text(i, "algorithm")] += csv.number(i, "detection_ratio");
	}
	const Csv chart = read_csv(dir + "/report/detection.csv");
	ASSERT_EQ(chart.rows.size(), 1u) << "only the tagged scene is a case";
	EXPECT_EQ(chart.text(0, "case"), "builtin tag");
	for (const char *method : {"mean", "detection-focus"})
		EXPECT_NEAR(chart.number(0, method), sum[method] / 2.0, 1e-5) << method;

	const std::string md = read_file(dir + "/report/report.md");
	const std::vector<std::string> figures = figures_of(md);
	for (const char *expected : {"detection.png", "builtin_tag-trace.png", "builtin-trace.png"})
		EXPECT_NE(std::find(figures.begin(), figures.end(), expected), figures.end())
			<< expected << " not in report.md";
	for (const std::string &f : figures)
		expect_valid_png(dir + "/report/" + f);
	expect_every_script_drawn(dir + "/report");
	const std::string gp = read_file(dir + "/report/detection.gp");
	EXPECT_NE(gp.find("set ylabel 'frames with the tag found / frames with it in view'"),
		  std::string::npos)
		<< gp;
	EXPECT_NE(gp.find("set yrange [0:1]"), std::string::npos) << gp;
	EXPECT_NE(gp.find("title 'detection-focus'"), std::string::npos) << gp;
}

/* --paper-cases' Table I (issue 5): one case, the methods that never probe and the
 * particle filter, a few frames: the documented columns, N_cor ≤ N_det, the frames
 * that are not probes as asked, decisions as defined; the report's N_cor figure. */
TEST(AeBench, PaperCaseTableI)
{
	const std::string dir = temp_dir();
	ASSERT_FALSE(dir.empty());
	const Result r = run_bench({"--case", "test-focus", "--methods",
				    "fixed,mean,particle-filter", "--frames", "4", "--width", "320",
				    "--height", "240", "--csv", dir + "/t.csv", "--md", dir + "/t.md",
				    "--report", dir + "/report"},
				   dir);
	ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
	const Csv csv = read_csv(dir + "/t.csv");
	ASSERT_EQ(csv.rows.size(), 3u);
	for (std::size_t row = 0; row < 3; row++) {
		SCOPED_TRACE(csv.text(row, "method"));
		EXPECT_EQ(csv.text(row, "case"), "test-focus");
		EXPECT_EQ(csv.number(row, "output_frames"), 4.0);
		EXPECT_GE(csv.number(row, "lines_detected_mean"), csv.number(row, "lines_correct_mean"));
		EXPECT_GE(csv.number(row, "lines_correct_mean"), 0.0);
		EXPECT_GE(csv.number(row, "cpu_ms_per_decision"), 0.0);
	}
	EXPECT_EQ(csv.text(0, "method"), "fixed");
	EXPECT_EQ(csv.number(0, "decisions"), 4.0) << "a method that never probes decides every frame";
	EXPECT_EQ(csv.number(0, "probe_frames_per_decision"), 0.0);
	EXPECT_EQ(csv.text(2, "method"), "particle-filter");
	EXPECT_GT(csv.number(2, "frames"), 4.0) << "its initial scan's probes";
	EXPECT_GT(csv.number(2, "probe_frames_per_decision"), 0.0);
	const std::string md = read_file(dir + "/t.md");
	EXPECT_NE(md.find("| test-focus |"), std::string::npos) << md;
	EXPECT_NE(md.find("particle-filter N̄_cor"), std::string::npos) << md;
	EXPECT_TRUE(std::ifstream(dir + "/report/table-i-correct-lines.csv").good());
	if (have_gnuplot())
		expect_valid_png(dir + "/report/table-i-correct-lines.png");
}

TEST(AeBench, UnknownPaperCaseOrMethodIsABadArgument)
{
	const std::string dir = temp_dir();
	ASSERT_FALSE(dir.empty());
	Result r = run_bench({"--case", "no-such-case"}, dir);
	EXPECT_EQ(r.exit_code, 2);
	EXPECT_NE(r.stderr_text.find("unknown case 'no-such-case' (the cases: normal,"),
		  std::string::npos)
		<< r.stderr_text;
	r = run_bench({"--paper-cases", "--methods", "mean,no-such-method"}, dir);
	EXPECT_EQ(r.exit_code, 2);
	EXPECT_NE(r.stderr_text.find("unknown method 'no-such-method'"), std::string::npos)
		<< r.stderr_text;
}

/* --rig (issue 20): two cameras on the halves of the room, one decision for
 * both: no frame apart, converged within 30 frames to ≥ 95 % of the joint
 * oracle, a row per camera and the joint one; with the defaults (control
 * delay 3) beside hdrsimsrc's delay of 1. */
TEST(AeBench, RigKeepsBothCamerasOnOneSetting)
{
	const std::string dir = temp_dir();
	ASSERT_FALSE(dir.empty());
	for (const char *delay : {"", "1"}) {
		SCOPED_TRACE(std::string("control delay ") + (*delay ? delay : "default"));
		std::vector<std::string> args = {"--rig", "--quick", "--algorithms", "mean",
						 "--csv", dir + "/rig.csv", "--md", dir + "/rig.md"};
		if (*delay)
			args.insert(args.end(), {"--control-delay", delay});
		const Result r = run_bench(args, dir);
		ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
		const Csv csv = read_csv(dir + "/rig.csv");
		ASSERT_EQ(csv.rows.size(), 3u);
		const char *const cameras[] = {"left half", "right half", "both (joint)"};
		for (std::size_t row = 0; row < 3; row++) {
			SCOPED_TRACE(cameras[row]);
			EXPECT_EQ(csv.text(row, "scene"), "builtin");
			EXPECT_EQ(csv.text(row, "algorithm"), "mean");
			EXPECT_EQ(csv.text(row, "camera"), cameras[row]);
			EXPECT_EQ(csv.number(row, "frames_apart"), 0.0);
			EXPECT_EQ(csv.number(row, "probe_frames"), 0.0) << "mean never probes";
			EXPECT_EQ(csv.number(row, "members"), 2.0);
			EXPECT_EQ(csv.number(row, "frames"), 40.0);
			EXPECT_GT(csv.number(row, "alone_metric"), 0.0);
			EXPECT_GT(csv.number(row, "rig_metric"), 0.0);
			EXPECT_EQ(csv.number(row, "rig_ev_us"), csv.number(0, "rig_ev_us"));
		}
		EXPECT_GE(csv.number(2, "converged_frame"), 0.0);
		EXPECT_LE(csv.number(2, "converged_frame"), 30.0);
		EXPECT_EQ(csv.number(2, "meets_criterion"), 1.0);
		EXPECT_GE(csv.number(2, "rig_over_alone"), 0.95);
		/* One setting cannot be best for halves 2x apart in brightness. */
		EXPECT_LT(std::min(csv.number(0, "rig_over_alone"), csv.number(1, "rig_over_alone")),
			  0.95);
		const std::string md = read_file(dir + "/rig.md");
		EXPECT_NE(md.find("| builtin | mean | both (joint) |"), std::string::npos) << md;
	}
}

} /* namespace */

int main(int argc, char **argv)
{
	::testing::InitGoogleTest(&argc, argv);
	if (argc != 2 && argc != 3) {
		std::fprintf(stderr, "usage: test_ae_bench PATH_OF_AE_BENCH [PATH_OF_AE_MAKE_STACK]\n");
		return 2;
	}
	g_ae_bench = argv[1];
	if (argc == 3)
		g_ae_make_stack = argv[2];
	return RUN_ALL_TESTS();
}
