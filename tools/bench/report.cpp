/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "report.h"

#include <sys/wait.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include <opencv2/core/version.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "autoexposure/exposure_settings.h"

namespace autoexposure::bench {

namespace {

namespace fs = std::filesystem;

/* Contact-sheet tiles: small enough that a sheet of a few dozen stays ~100 KB. */
constexpr int kTileWidthPx = 160;
constexpr int kGapPx = 6;
constexpr int kLabelLinePx = 14;
constexpr int kTitlePx = 26;
constexpr double kFontScale = 0.4;

/* Wong's colour-blind-safe palette, one colour per method. */
const char *const kColours[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
				"#E69F00", "#56B4E9", "#000000", "#F0E442"};
/* gnuplot dash types and point types per start ratio, in order of first use. */
const int kDashTypes[] = {1, 2, 3, 4, 5};
const char *const kDashNames[] = {"solid", "dashed", "dotted", "dash-dot", "dash-dot-dot"};
const int kSettledPoints[] = {9, 11, 5, 13, 3};

template <typename T, std::size_t N> const T &cycle(const T (&a)[N], std::size_t i)
{
	return a[i % N];
}

std::string shell_quoted(const std::string &s)
{
	std::string q = "'";
	for (char c : s)
		q += c == '\'' ? std::string("'\\''") : std::string(1, c);
	return q + "'";
}

/* A gnuplot single-quoted string. */
std::string gp_quoted(const std::string &s)
{
	std::string q = "'";
	for (char c : s)
		q += c == '\'' ? std::string("''") : std::string(1, c);
	return q + "'";
}

/* What cv::putText's Hershey fonts can draw: ASCII. */
std::string ascii(const std::string &s)
{
	std::string out;
	for (std::size_t i = 0; i < s.size(); i++) {
		if (s.compare(i, 2, "\xC3\x97") == 0) { /* × */
			out += 'x';
			i++;
		} else if (s.compare(i, 2, "\xC2\xB5") == 0) { /* µ */
			out += 'u';
			i++;
		} else if (static_cast<unsigned char>(s[i]) < 0x80) {
			out += s[i];
		}
	}
	return out;
}

/* A file name for a scene label: letters, digits, '.', '-', '_' only, unique. */
std::string file_stem(const std::string &label, std::set<std::string> *used)
{
	std::string stem;
	for (char c : label)
		stem += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.' ? c : '_';
	if (stem.empty() || stem[0] == '.')
		stem = "scene" + stem;
	std::string unique = stem;
	for (int n = 2; used->count(unique); n++)
		unique = stem + "-" + std::to_string(n);
	used->insert(unique);
	return unique;
}

std::string format(const char *fmt, double v)
{
	char buf[64];
	std::snprintf(buf, sizeof(buf), fmt, v);
	return buf;
}

/* A gray tile of @p image at kTileWidthPx, aspect kept. */
cv::Mat tile_of(const ImageView &image)
{
	if (image.format != PixelFormat::Gray8 || !image.valid())
		return {};
	const cv::Mat gray(image.height, image.width, CV_8UC1, const_cast<std::uint8_t *>(image.data),
			   static_cast<std::size_t>(image.stride_bytes));
	const int h = std::max(1, static_cast<int>(std::lround(
		static_cast<double>(kTileWidthPx) * image.height / image.width)));
	cv::Mat tile;
	cv::resize(gray, tile, cv::Size(kTileWidthPx, h), 0, 0, cv::INTER_AREA);
	return tile;
}

void put_text(cv::Mat *canvas, const std::string &text, int x, int baseline_y)
{
	cv::putText(*canvas, ascii(text), cv::Point(x, baseline_y), cv::FONT_HERSHEY_SIMPLEX,
		    kFontScale, cv::Scalar(0), 1, cv::LINE_AA);
}

/* One line of /proc/cpuinfo or /etc/os-release: the value after @p key. */
std::string line_value(const char *file, const std::string &key, char separator)
{
	std::ifstream f(file);
	std::string line;
	while (std::getline(f, line)) {
		if (line.rfind(key, 0) != 0)
			continue;
		const std::size_t at = line.find(separator);
		if (at == std::string::npos)
			continue;
		std::string v = line.substr(at + 1);
		v.erase(0, v.find_first_not_of(" \t\""));
		while (!v.empty() && (v.back() == '"' || v.back() == ' '))
			v.pop_back();
		return v;
	}
	return "unknown";
}

std::string machine_description()
{
	std::string m = line_value("/proc/cpuinfo", "model name", ':') + ", " +
			std::to_string(std::thread::hardware_concurrency()) + " threads, " +
			line_value("/etc/os-release", "PRETTY_NAME", '=');
#ifdef __VERSION__
	m += ", compiler " + std::string(__VERSION__);
#endif
	return m + ", OpenCV " + CV_VERSION;
}

std::string utc_now()
{
	const std::time_t t = std::time(nullptr);
	std::tm tm{};
	gmtime_r(&t, &tm);
	char buf[32];
	std::strftime(buf, sizeof(buf), "%Y-%m-%d %H:%M UTC", &tm);
	return buf;
}

/* Exit status of a shell command, −1 when it did not exit normally. */
int run_shell(const std::string &command)
{
	const int status = std::system(command.c_str());
	return status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class TextFile
{
public:
	explicit TextFile(const fs::path &path) : path_(path), f_(std::fopen(path.c_str(), "w")) {}
	~TextFile()
	{
		if (f_)
			std::fclose(f_);
	}
	TextFile(const TextFile &) = delete;
	TextFile &operator=(const TextFile &) = delete;

	std::FILE *get() const { return f_; }
	/** Closes; false and *error when the file could not be written. */
	bool close(std::string *error)
	{
		const bool ok = f_ && std::fclose(f_) == 0;
		f_ = nullptr;
		if (!ok)
			*error = "cannot write " + path_.filename().string();
		return ok;
	}

private:
	fs::path path_;
	std::FILE *f_;
};

} /* namespace */

Plotter Plotter::find()
{
	Plotter p;
	const char *env = std::getenv("AE_BENCH_GNUPLOT");
	const std::string program = env ? env : "gnuplot";
	if (program.empty() || program == "none") {
		p.why_none = "AE_BENCH_GNUPLOT is \"" + program + "\"";
		return p;
	}
	for (const char *terminal : {"pngcairo", "png"}) {
		const std::string probe = shell_quoted(program) + " -e " +
					  shell_quoted(std::string("set terminal ") + terminal) +
					  " >/dev/null 2>&1";
		if (run_shell(probe) == 0) {
			p.program = program;
			p.terminal = terminal;
			return p;
		}
	}
	p.why_none = "`" + program + "` does not run or has neither the pngcairo nor the png terminal";
	return p;
}

Report::Scene &Report::scene(const std::string &label)
{
	for (Scene &s : scenes_)
		if (s.label == label)
			return s;
	scenes_.push_back({label, {}, {}});
	return scenes_.back();
}

const Report::OracleEntry *Report::oracle_of(const Scene &scene,
					     const std::string &algorithm) const
{
	for (const OracleEntry &o : scene.oracles)
		if (o.algorithm == algorithm)
			return &o;
	return nullptr;
}

std::vector<std::string> Report::algorithms() const
{
	std::vector<std::string> names;
	for (const Scene &s : scenes_)
		for (const OracleEntry &o : s.oracles)
			if (std::find(names.begin(), names.end(), o.algorithm) == names.end())
				names.push_back(o.algorithm);
	return names;
}

void Report::add_oracle(const std::string &scene_label, const std::string &algorithm,
			const sim::Oracle &oracle, const std::vector<sim::Oracle> &probes,
			const ImageView &frame)
{
	scene(scene_label).oracles.push_back({algorithm, oracle, probes, tile_of(frame)});
}

void Report::add_run(const std::string &scene_label, const std::string &algorithm,
		     std::size_t row, const std::vector<sim::LoopFrame> &frames, int final_frames,
		     const ImageView &settled)
{
	Scene &s = scene(scene_label);
	const OracleEntry *oracle = oracle_of(s, algorithm);
	RunEntry r;
	r.algorithm = algorithm;
	r.row = row;
	for (const sim::LoopFrame &f : frames) {
		r.exposure_value_us.push_back(exposure_value_us(f.taken_with));
		r.metric_ratio.push_back(oracle ? f.output.metric / oracle->oracle.metric
						: std::nan(""));
	}
	const int count = static_cast<int>(frames.size());
	const int window = std::clamp(final_frames, 1, std::max(count, 1));
	double log_sum = 0.0;
	for (int n = count - window; n < count; n++)
		log_sum += std::log(r.exposure_value_us[static_cast<std::size_t>(n)]) / window;
	r.settled_exposure_value_us = count ? std::exp(log_sum) : std::nan("");
	r.settled_exposure_us = count ? frames.back().taken_with.exposure_us : std::nan("");
	r.tile = tile_of(settled);
	s.runs.push_back(std::move(r));
}

namespace {

/* Absolute @p path as report.md names it: relative to the report's folder
 * @p report (absolute, normal) when it lies within that folder's parent,
 * else <...>/NAME. Lexical, so neither the working directory nor symbolic
 * links change it. */
std::string shown_path(const fs::path &path, const fs::path &report)
{
	fs::path normal = path.lexically_normal();
	if (!normal.has_filename() && normal.has_relative_path())
		normal = normal.parent_path(); /* a trailing '/' */
	const fs::path rel = normal.lexically_relative(report);
	int ups = 0;
	for (const fs::path &part : rel)
		ups += part == "..";
	if (!rel.empty() && ups <= 1)
		return rel.string();
	return "<...>/" + normal.filename().string();
}

} /* namespace */

std::string Report::command_line(int argc, char **argv, const std::string &report_dir)
{
	std::error_code ec;
	fs::path report = fs::absolute(report_dir, ec).lexically_normal();
	if (!report.has_filename())
		report = report.parent_path();
	std::string line;
	for (int i = 0; i < argc; i++) {
		std::string arg = i ? argv[i] : fs::path(argv[0]).filename().string();
		/* The path starts the argument or follows a word and ':' or '='
		 * (stack:/…, --csv=/…). */
		std::size_t at = std::string::npos;
		const std::size_t lead = arg.find_first_not_of(
			"abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_");
		if (!arg.empty() && arg[0] == '/')
			at = 0;
		else if (lead != std::string::npos && lead > 0 && lead + 1 < arg.size() &&
			 (arg[lead] == ':' || arg[lead] == '=') && arg[lead + 1] == '/')
			at = lead + 1;
		if (i && at != std::string::npos) {
			const fs::path path = arg.substr(at);
			arg = arg.substr(0, at) +
			      (ec ? "<...>/" + path.filename().string() : shown_path(path, report));
		}
		const bool plain = !arg.empty() &&
			arg.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
					      "0123456789-_./,:=+@") == std::string::npos;
		line += (i ? " " : "") + (plain ? arg : shell_quoted(arg));
	}
	return line;
}

namespace {

/* The figures and data of one scene, named after its file stem. */
struct SceneFiles {
	std::string stem;
	std::string trace() const { return stem + "-trace"; }
	std::string sweep() const { return stem + "-sweep"; }
	std::string frames() const { return stem + "-frames.png"; }
};

/* The settings line every script starts with. */
std::string gp_preamble(const Plotter &plotter, const std::string &png, int width, int height)
{
	const std::string terminal = plotter.terminal.empty() ? "pngcairo" : plotter.terminal;
	std::string s = "# Drawn by ae-bench --report; `gnuplot " + png.substr(0, png.size() - 4) +
			".gp` in this folder draws it again.\n";
	s += "set terminal " + terminal + " noenhanced size " + std::to_string(width) + "," +
	     std::to_string(height) + (terminal == "pngcairo" ? " font 'sans,11'" : "") + "\n";
	s += "set encoding utf8\nset output " + gp_quoted(png) + "\n";
	s += "set datafile separator comma\nset datafile columnheaders\nset grid\n";
	return s;
}

bool write_text(const fs::path &path, const std::string &text, std::string *error)
{
	TextFile f(path);
	if (f.get())
		std::fputs(text.c_str(), f.get());
	return f.close(error);
}

} /* namespace */

BarChart BarChart::from_table(const ResultTable &table, const std::string &case_key,
			      const std::string &method_key, const std::string &value_key,
			      const std::string &error_key)
{
	BarChart c;
	struct Sum {
		double value = 0.0, error = 0.0;
		int values = 0, errors = 0;
	};
	std::vector<std::vector<Sum>> sums; /* [case][method] */
	auto position = [](std::vector<std::string> *names, const std::string &name) {
		const auto at = std::find(names->begin(), names->end(), name);
		if (at != names->end())
			return static_cast<std::size_t>(at - names->begin());
		names->push_back(name);
		return names->size() - 1;
	};
	for (std::size_t r = 0; r < table.rows(); r++) {
		const double v = table.number(r, value_key);
		if (std::isnan(v))
			continue;
		const std::size_t i = position(&c.cases, table.text(r, case_key));
		const std::size_t j = position(&c.methods, table.text(r, method_key));
		sums.resize(c.cases.size());
		for (std::vector<Sum> &row : sums)
			row.resize(c.methods.size());
		Sum &s = sums[i][j];
		s.value += v;
		s.values++;
		const double e = error_key.empty() ? std::nan("") : table.number(r, error_key);
		if (!std::isnan(e)) {
			s.error += e;
			s.errors++;
		}
	}
	for (const std::vector<Sum> &row : sums) {
		std::vector<double> values, errors;
		for (const Sum &s : row) {
			values.push_back(s.values ? s.value / s.values : std::nan(""));
			errors.push_back(s.errors ? s.error / s.errors : std::nan(""));
		}
		c.values.push_back(values);
		if (!error_key.empty())
			c.errors.push_back(errors);
	}
	return c;
}

bool write_bar_chart(const std::string &dir, const BarChart &chart, const Plotter &plotter,
		     const std::vector<std::string> &colours, std::string *error)
{
	const bool with_errors = !chart.errors.empty();
	bool shaped = !chart.name.empty() && chart.values.size() == chart.cases.size() &&
		      (!with_errors || chart.errors.size() == chart.cases.size());
	for (std::size_t i = 0; shaped && i < chart.cases.size(); i++)
		shaped = chart.values[i].size() == chart.methods.size() &&
			 (!with_errors || chart.errors[i].size() == chart.methods.size());
	if (!shaped) {
		*error = "bar chart '" + chart.name + "': no name, or values (and errors) not " +
			 std::to_string(chart.cases.size()) + " cases × " +
			 std::to_string(chart.methods.size()) + " methods";
		return false;
	}
	const fs::path root(dir);
	{
		TextFile csv(root / (chart.name + ".csv"));
		if (!csv.get())
			return csv.close(error);
		std::fprintf(csv.get(), "case");
		for (const std::string &m : chart.methods) {
			std::fprintf(csv.get(), ",%s", csv_quoted(m).c_str());
			if (with_errors)
				std::fprintf(csv.get(), ",%s", csv_quoted(m + " error").c_str());
		}
		std::fprintf(csv.get(), "\n");
		for (std::size_t i = 0; i < chart.cases.size(); i++) {
			std::fprintf(csv.get(), "%s", csv_quoted(chart.cases[i]).c_str());
			for (std::size_t j = 0; j < chart.methods.size(); j++) {
				std::fprintf(csv.get(), ",%s", csv_number(chart.values[i][j]).c_str());
				if (with_errors) {
					const double e = chart.errors[i][j];
					std::fprintf(csv.get(), ",%s",
						     csv_number(std::isnan(e) ? 0.0 : e).c_str());
				}
			}
			std::fprintf(csv.get(), "\n");
		}
		if (!csv.close(error))
			return false;
	}

	std::string gp = gp_preamble(plotter, chart.name + ".png", 1000, 600);
	gp += "set title " + gp_quoted(chart.title) + "\n";
	gp += "set ylabel " + gp_quoted(chart.y_label) + "\n";
	gp += "set yrange [" + format("%g", chart.y_min) + ":" +
	      (std::isnan(chart.y_max) ? std::string("*") : format("%g", chart.y_max)) + "]\n";
	gp += "set style data histogram\n";
	gp += with_errors ? "set style histogram errorbars gap 2 lw 1\n"
			  : "set style histogram clustered gap 2\n";
	gp += "set style fill solid 0.8 border -1\nset xtics rotate by -25\n";
	gp += "set key outside right top\nset rmargin at screen 0.78\n";
	const std::size_t per_method = with_errors ? 2 : 1;
	std::string plot;
	for (std::size_t j = 0; j < chart.methods.size(); j++) {
		const std::size_t column = 2 + per_method * j;
		std::string using_ = std::to_string(column);
		if (with_errors)
			using_ += ":" + std::to_string(column + 1);
		const std::string c = j < colours.size() && !colours[j].empty()
					      ? colours[j]
					      : std::string(cycle(kColours, j));
		plot += (j ? ", \\\n     ''" : "plot " + gp_quoted(chart.name + ".csv")) +
			std::string(" using ") + using_ + (j ? "" : ":xtic(1)") + " lc rgb " +
			gp_quoted(c) + " title " + gp_quoted(chart.methods[j]);
	}
	if (plot.empty()) /* no methods: the cases alone, on an empty plot */
		plot = "plot " + gp_quoted(chart.name + ".csv") + " using (NaN):xtic(1) notitle";
	gp += plot + "\n";
	return write_text(root / (chart.name + ".gp"), gp, error);
}

void Report::add_chart(const BarChart &chart, const std::string &heading, const std::string &text)
{
	charts_.push_back({chart, heading, text});
}

/* What every file of one write() shares. */
struct Report::Output {
	fs::path root;
	const ResultTable &table;
	const Plotter &plotter;
	std::vector<std::string> methods; /* colours in this order */
	std::vector<std::string> scripts; /* gnuplot scripts, in drawing order */

	std::string colour(const std::string &algorithm) const
	{
		const auto at = std::find(methods.begin(), methods.end(), algorithm);
		return std::string(cycle(kColours, static_cast<std::size_t>(at - methods.begin())));
	}
};

/* One scene's start labels in order of first use, for dash and point types
 * and the sheet's rows (a stack's differ from R×'s). */
struct Report::SceneStarts {
	std::vector<std::string> labels;

	SceneStarts(const Scene &s, const ResultTable &table)
	{
		for (const RunEntry &r : s.runs) {
			const std::string label = table.text(r.row, "start_label");
			if (std::find(labels.begin(), labels.end(), label) == labels.end())
				labels.push_back(label);
		}
	}
	std::size_t index(const std::string &label) const
	{
		return static_cast<std::size_t>(std::find(labels.begin(), labels.end(), label) -
						labels.begin());
	}
	std::string styles() const
	{
		std::string text;
		for (std::size_t i = 0; i < labels.size(); i++)
			text += (i ? ", " : "") + std::string(cycle(kDashNames, i)) + ": from " +
				labels[i];
		return text;
	}
};

/* Exposure and metric / oracle per frame: frame, then two columns a run. */
bool Report::write_trace(Output &out, const Scene &s, const SceneStarts &starts,
			 const std::string &name, std::string *error)
{
	const fs::path &root = out.root;
	const ResultTable &table = out.table;
	TextFile csv(root / (name + ".csv"));
	if (!csv.get())
		return csv.close(error);
	std::size_t longest = 0;
	std::fprintf(csv.get(), "frame");
	for (const RunEntry &r : s.runs) {
		const std::string run = r.algorithm + " " + table.text(r.row, "start_label");
		std::fprintf(csv.get(), ",%s,%s",
			     csv_quoted(run + " exposure_value_us").c_str(),
			     csv_quoted(run + " metric_ratio").c_str());
		longest = std::max(longest, r.exposure_value_us.size());
	}
	std::fprintf(csv.get(), "\n");
	for (std::size_t n = 0; n < longest; n++) {
		std::fprintf(csv.get(), "%zu", n);
		for (const RunEntry &r : s.runs) {
			const bool has = n < r.exposure_value_us.size();
			std::fprintf(csv.get(), ",%s,%s",
				     has ? csv_number(r.exposure_value_us[n]).c_str() : "",
				     has ? csv_number(r.metric_ratio[n]).c_str() : "");
		}
		std::fprintf(csv.get(), "\n");
	}
	if (!csv.close(error))
		return false;

	std::string gp = gp_preamble(out.plotter, name + ".png", 1000, 760);
	gp += "set multiplot layout 2,1 title " +
	      gp_quoted(s.label + ": every run frame by frame (" + starts.styles() + ")") +
	      "\n";
	gp += "set lmargin 12\nset rmargin at screen 0.76\nset xlabel 'frame'\n";
	gp += "set key outside right top\n";
	gp += "set ylabel 'exposure value (ms, shutter × gain)'\nset logscale y\n";
	std::string exposure_plot, ratio_plot;
	for (std::size_t i = 0; i < s.runs.size(); i++) {
		const RunEntry &r = s.runs[i];
		const std::string style =
			" with lines lw 2 lc rgb " + gp_quoted(out.colour(r.algorithm)) +
			" dt " +
			std::to_string(cycle(kDashTypes, starts.index(table.text(r.row, "start_label"))));
		const std::string title =
			r.algorithm + " from " + table.text(r.row, "start_label");
		const std::string sep = i ? ", \\\n     " : "plot ";
		const std::string data = i ? "''" : gp_quoted(name + ".csv");
		exposure_plot += sep + data + " using 1:($" + std::to_string(2 + 2 * i) +
				 "/1000)" + style + " title " + gp_quoted(title);
		ratio_plot += sep + data + " using 1:" + std::to_string(3 + 2 * i) +
			      style + " notitle";
	}
	gp += exposure_plot + "\n";
	gp += "unset logscale y\nset ylabel 'metric / oracle metric'\n";
	gp += ratio_plot + "\nunset multiplot\n";
	if (!s.runs.empty()) {
		if (!write_text(root / (name + ".gp"), gp, error))
			return false;
		out.scripts.push_back(name);
	}
	return true;
}

/* The oracle's sweep at its gain, the oracle and each run's settled point. */
bool Report::write_sweep(Output &out, const Scene &s, const SceneStarts &starts,
			 const std::string &name, std::string *error)
{
	const fs::path &root = out.root;
	const ResultTable &table = out.table;
	TextFile csv(root / (name + ".csv"));
	if (!csv.get())
		return csv.close(error);
	std::fprintf(csv.get(),
		     "algorithm,kind,start,exposure_value_us,metric_ratio,gain_db\n");
	for (const OracleEntry &o : s.oracles) {
		std::vector<sim::Oracle> curve;
		for (const sim::Oracle &p : o.probes)
			if (p.settings.gain_db == o.oracle.settings.gain_db)
				curve.push_back(p);
		std::sort(curve.begin(), curve.end(),
			  [](const sim::Oracle &a, const sim::Oracle &b) {
				  return a.settings.exposure_us < b.settings.exposure_us;
			  });
		for (const sim::Oracle &p : curve)
			std::fprintf(csv.get(), "%s,sweep,,%s,%s,%s\n",
				     csv_quoted(o.algorithm).c_str(),
				     csv_number(exposure_value_us(p.settings)).c_str(),
				     csv_number(p.metric / o.oracle.metric).c_str(),
				     csv_number(p.settings.gain_db).c_str());
		std::fprintf(csv.get(), "%s,oracle,,%s,1,%s\n",
			     csv_quoted(o.algorithm).c_str(),
			     csv_number(exposure_value_us(o.oracle.settings)).c_str(),
			     csv_number(o.oracle.settings.gain_db).c_str());
	}
	for (const RunEntry &r : s.runs)
		std::fprintf(csv.get(), "%s,settled,%s,%s,%s,\n",
			     csv_quoted(r.algorithm).c_str(),
			     csv_quoted(table.text(r.row, "start_label")).c_str(),
			     csv_number(r.settled_exposure_value_us).c_str(),
			     csv_number(table.number(r.row, "final_ratio")).c_str());
	if (!csv.close(error))
		return false;

	std::string gp = gp_preamble(out.plotter, name + ".png", 1000, 640);
	gp += "set title " +
	      gp_quoted(s.label + ": metric against exposure, frame 0 at the oracle's gain") +
	      "\n";
	gp += "set xlabel 'exposure value (ms, shutter × gain)'\nset logscale x\n";
	gp += "set ylabel 'metric / oracle metric (mean: brightness / target)'\n";
	/* Near the oracle: mean's brightness runs on towards white (2.5),
	 * noise-aware's metric far below zero where noise dominates. */
	gp += "set yrange [-0.5:1.5]\n";
	gp += "set rmargin at screen 0.76\nset key outside right top\n";
	const std::string data = gp_quoted(name + ".csv");
	std::string plot;
	auto add = [&](const std::string &line) {
		plot += (plot.empty() ? "plot " : ", \\\n     ") + line;
	};
	for (const OracleEntry &o : s.oracles) {
		const std::string lc = " lc rgb " + gp_quoted(out.colour(o.algorithm));
		const std::string is = "strcol(1) eq " + gp_quoted(o.algorithm);
		add((plot.empty() ? data : "''") + " using (" + is +
		    " && strcol(2) eq 'sweep' ? $4/1000 : NaN):5 with lines lw 2" + lc +
		    " title " + gp_quoted(o.algorithm));
		add("'' using (" + is + " && strcol(2) eq 'oracle' ? $4/1000 : NaN):5 with "
		    "points pt 7 ps 2" + lc + " notitle");
		for (std::size_t i = 0; i < starts.labels.size(); i++)
			add("'' using (" + is + " && strcol(2) eq 'settled' && strcol(3) eq " +
			    gp_quoted(starts.labels[i]) + " ? $4/1000 : NaN):5 with points pt " +
			    std::to_string(cycle(kSettledPoints, i)) + " ps 2" + lc +
			    " notitle");
	}
	add("keyentry with points pt 7 ps 2 lc rgb 'black' title 'oracle'");
	for (std::size_t i = 0; i < starts.labels.size(); i++)
		add("keyentry with points pt " + std::to_string(cycle(kSettledPoints, i)) +
		    " ps 2 lc rgb 'black' title " +
		    gp_quoted("settled from " + starts.labels[i]));
	gp += plot + "\n";
	if (!s.oracles.empty()) {
		if (!write_text(root / (name + ".gp"), gp, error))
			return false;
		out.scripts.push_back(name);
	}
	return true;
}

/* Contact sheet: a row for the oracles, one per start; a column per method. */
bool Report::write_contact_sheet(const Output &out, const Scene &s, const SceneStarts &starts,
				 const std::string &file, std::string *error)
{
	const ResultTable &table = out.table;
	std::vector<std::string> rows{"oracle"};
	for (const std::string &st : starts.labels)
		rows.push_back(st);
	int tile_h = 0;
	for (const OracleEntry &o : s.oracles)
		tile_h = std::max(tile_h, o.tile.rows);
	const int label_h = 2 * kLabelLinePx + 4;
	const int cell_w = kTileWidthPx + kGapPx, cell_h = tile_h + label_h + kGapPx;
	const int cols = static_cast<int>(s.oracles.size());
	if (cols == 0 || tile_h == 0)
		return true;
	cv::Mat sheet(kTitlePx + cell_h * static_cast<int>(rows.size()) + kGapPx,
		      kGapPx + cell_w * cols, CV_8UC1, cv::Scalar(255));
	put_text(&sheet, s.label, kGapPx, kTitlePx - 9);
	auto place = [&](const cv::Mat &tile, int row, int col, const std::string &line1,
			 const std::string &line2) {
		const int x = kGapPx + col * cell_w, y = kTitlePx + row * cell_h;
		if (!tile.empty())
			tile.copyTo(sheet(cv::Rect(x, y, tile.cols, tile.rows)));
		put_text(&sheet, line1, x, y + tile_h + kLabelLinePx);
		put_text(&sheet, line2, x, y + tile_h + 2 * kLabelLinePx);
	};
	for (int c = 0; c < cols; c++) {
		const OracleEntry &o = s.oracles[static_cast<std::size_t>(c)];
		place(o.tile, 0, c, o.algorithm,
		      "oracle " + format("%.3g ms", o.oracle.settings.exposure_us / 1000.0) +
			      format(" %.0f dB", o.oracle.settings.gain_db));
	}
	for (const RunEntry &r : s.runs) {
		int c = 0;
		while (c < cols && s.oracles[static_cast<std::size_t>(c)].algorithm !=
					   r.algorithm)
			c++;
		if (c == cols)
			continue;
		place(r.tile, 1 + static_cast<int>(starts.index(table.text(r.row, "start_label"))), c,
		      r.algorithm,
		      "from " + table.text(r.row, "start_label") + ": " +
			      format("%.3g ms", r.settled_exposure_us / 1000.0));
	}
	if (!cv::imwrite((out.root / file).string(), sheet,
			 {cv::IMWRITE_PNG_COMPRESSION, 9})) {
		*error = "cannot write " + file;
		return false;
	}
	return true;
}

/* Bar charts: paper 002's Fig. 11a (RANSAC survivors) where the camera
 * moved, the detection ratio where there was a tag, then those added. */
std::vector<Report::ChartEntry> Report::all_charts(const ResultTable &table) const
{
	std::vector<ChartEntry> charts;
	BarChart klt = BarChart::from_table(table, "scene", "algorithm", "klt_inliers_mean",
					    "klt_inliers_sd");
	klt.name = "klt";
	klt.title = "KLT tracks passing the RANSAC homography check (mean ± sd per frame "
		    "pair, converged part)";
	klt.y_label = "RANSAC inliers per frame pair";
	if (!klt.cases.empty())
		charts.push_back({klt, "Features tracked frame to frame",
				  "RANSAC inliers per moving scene and method (paper 002 Fig. 11a)."});
	BarChart detection =
		BarChart::from_table(table, "scene", "algorithm", "detection_ratio");
	detection.name = "detection";
	detection.title = "AprilTag detection ratio (mean of the starts)";
	detection.y_label = "frames with the tag found / frames with it in view";
	detection.y_max = 1.0;
	if (!detection.cases.empty())
		charts.push_back({detection, "Detection ratio",
				  "Per scene and method, the share of the frames with the tag "
				  "wholly in view in which the detector found it."});
	charts.insert(charts.end(), charts_.begin(), charts_.end());
	return charts;
}

bool Report::write(const std::string &dir, const ResultTable &table, const ReportContext &context,
		   const Plotter &plotter, std::string *error) const
{
	std::error_code ec;
	fs::create_directories(dir, ec);
	if (ec) {
		*error = "cannot create " + dir + ": " + ec.message();
		return false;
	}
	const fs::path root(dir);
	if (!table.write_csv((root / "runs.csv").string(), error))
		return false;

	Output files_out{root, table, plotter, algorithms(), {}};
	const std::vector<std::string> &methods = files_out.methods;
	auto colour = [&](const std::string &algorithm) { return files_out.colour(algorithm); };
	std::vector<std::string> &scripts = files_out.scripts;
	std::vector<SceneFiles> files;
	std::set<std::string> used;
	for (const Scene &s : scenes_) {
		const SceneFiles f{file_stem(s.label, &used)};
		files.push_back(f);
		const SceneStarts starts(s, table);
		if (!write_trace(files_out, s, starts, f.trace(), error) ||
		    !write_sweep(files_out, s, starts, f.sweep(), error) ||
		    !write_contact_sheet(files_out, s, starts, f.frames(), error))
			return false;
	}

	const std::vector<ChartEntry> charts = all_charts(table);
	for (const ChartEntry &c : charts) {
		std::vector<std::string> chart_colours;
		for (const std::string &m : c.chart.methods)
			chart_colours.push_back(std::find(methods.begin(), methods.end(), m) !=
							methods.end()
						? colour(m)
						: std::string());
		if (!write_bar_chart(dir, c.chart, plotter, chart_colours, error))
			return false;
		scripts.push_back(c.chart.name);
	}

	/* Draw; a script that fails is reported, the rest still drawn. */
	std::set<std::string> drawn;
	std::string failed;
	if (!plotter.program.empty())
		for (const std::string &name : scripts) {
			const int rc = run_shell("cd " + shell_quoted(dir) + " && " +
						 shell_quoted(plotter.program) + " " +
						 shell_quoted(name + ".gp"));
			if (rc == 0 && fs::exists(root / (name + ".png")))
				drawn.insert(name);
			else
				failed += (failed.empty() ? "" : ", ") + name + ".gp";
		}
	auto figure = [&](std::FILE *out, const std::string &name, const std::string &alt) {
		if (drawn.count(name))
			std::fprintf(out, "![%s](%s.png)\n\n", alt.c_str(), name.c_str());
		else
			std::fprintf(out, "*%s*: not drawn, see `%s.gp` and `%s.csv`.\n\n", alt.c_str(),
				     name.c_str(), name.c_str());
	};

	TextFile md(root / "report.md");
	std::FILE *out = md.get();
	if (!out)
		return md.close(error);
	std::fprintf(out, "# ae-bench report\n\n");
	std::fprintf(out, "Run of %s: %zu runs in %.0f s, on %s.\n\n", utc_now().c_str(), table.rows(),
		     context.seconds, machine_description().c_str());
	std::fprintf(out, "```\n%s\n```\n\n", context.command.c_str());
	std::fprintf(out, "Absolute paths of that command are shown relative to this folder, or "
			  "as `<...>/NAME` when outside its parent folder.\n\n");
	if (!plotter.program.empty())
		std::fprintf(out,
			     "Plots drawn by `%s` (terminal %s) from the CSV files beside this file; "
			     "`gnuplot NAME.gp` in this folder draws NAME.png again. Every run's row "
			     "is in `runs.csv`.\n\n",
			     plotter.program.c_str(), plotter.terminal.c_str());
	else
		std::fprintf(out,
			     "**No plots**: %s. The data of every plot is in the CSV files beside this "
			     "file, each with a gnuplot script: install gnuplot (Debian: `apt-get install "
			     "gnuplot-nox`) and run `gnuplot NAME.gp` in this folder to draw NAME.png, "
			     "or plot the CSV with any tool (`NAME.gp` says which columns). Every run's "
			     "row is in `runs.csv`. The contact sheets need no plotter.\n\n",
			     plotter.why_none.c_str());
	if (!failed.empty())
		std::fprintf(out, "**gnuplot failed** on %s.\n\n", failed.c_str());

	std::fprintf(out, "## Runs\n\n");
	if (context.tables)
		context.tables(out);
	for (const ChartEntry &c : charts) {
		std::fprintf(out, "\n## %s\n\n", c.heading.c_str());
		if (!c.text.empty())
			std::fprintf(out, "%s\n\n", c.text.c_str());
		figure(out, c.chart.name, c.chart.title);
	}
	for (std::size_t i = 0; i < scenes_.size(); i++) {
		const Scene &s = scenes_[i];
		const SceneFiles &f = files[i];
		std::fprintf(out, "\n## %s\n\n", s.label.c_str());
		if (!s.runs.empty())
			figure(out, f.trace(), s.label + ": exposure and metric / oracle per frame");
		if (!s.oracles.empty())
			figure(out, f.sweep(), s.label + ": metric against exposure, oracle and settled runs");
		if (fs::exists(root / f.frames()))
			std::fprintf(out, "![%s: oracle frame and last frame of each run](%s)\n\n",
				     s.label.c_str(), f.frames().c_str());
	}
	if (!md.close(error))
		return false;
	if (!failed.empty()) {
		*error = "gnuplot failed on " + failed;
		return false;
	}
	return true;
}

} /* namespace autoexposure::bench */
