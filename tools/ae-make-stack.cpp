/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * ae-make-stack: renders an exposure stack of a radiance scene through the
 * simulator's camera model — PNGs and an exposures.txt that hdrsimsrc
 * scene=stack:DIR and ae-bench --scene stack:DIR read back (docs/elements.md,
 * "Exposure stacks"). With --sequence N it writes N numbered sub-folders,
 * frame n of --motion each (scene=stack-seq:DIR).
 *
 *   ae-make-stack --scene builtin:default --exposures 0.0005,0.002,0.008 --out DIR
 *
 * Exit codes: 0 written, 1 failure (printed), 2 bad usage.
 */
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <sys/stat.h>

#include <opencv2/core.hpp>

#include "autoexposure/sim/exposure_stack.h"
#include "autoexposure/sim/frame_renderer.h"
#include "command_line.h"

using namespace autoexposure;

namespace {

using cli::kExitFailure;
using cli::kExitOk;
using cli::kExitUsage;

void usage(std::FILE *out)
{
	std::fprintf(out,
		"usage: ae-make-stack --exposures S[,S...] --out DIR [options]\n"
		"Renders a radiance scene at each exposure through the simulator's camera\n"
		"model and writes the images as PNGs plus DIR/exposures.txt.\n"
		"  --scene SPEC         radiance file (.exr, .hdr, .pfm) or builtin:NAME\n"
		"                       (default builtin:default)\n"
		"  --exposures S,...    exposure times in seconds\n"
		"  --gains DB,...       gain of each image (one value: all; default 0)\n"
		"  --out DIR            created if missing (its parent must exist)\n"
		"  --format F           gray8 (default), gray16 or bgr24\n"
		"  --bit-depth N        significant bits of gray16 (1..16, default 16)\n"
		"  --response R         linear (default), gamma or srgb\n"
		"  --width W --height H image size (default 640x480)\n"
		"  --seed N             noise seed of the first image, N + k of image k (default 1)\n"
		"  --sequence N         N numbered sub-folders 0..N-1, sub-folder n frame n\n"
		"                       of --motion (default 1: the stack in DIR itself)\n"
		"  --motion SPEC        camera motion of a sequence (default pan,speed=8)\n"
		"Exit codes: 0 written, 1 failure, 2 bad usage.\n");
}

struct Options {
	std::string scene = "builtin:default";
	std::vector<double> exposures_s;
	std::vector<double> gains_db;
	std::string out;
	sim::OutputFormat format = sim::OutputFormat::Gray8;
	int bit_depth = 16;
	sim::ResponseCurve response = sim::ResponseCurve::Linear;
	int width = 640, height = 480;
	int seed = 1;
	int sequence = 1;
	std::string motion = "pan,speed=8";
};

bool make_dir(const std::string &dir, std::string *error)
{
	struct stat st;
	if (::stat(dir.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
		return true;
	if (::mkdir(dir.c_str(), 0777) != 0) {
		*error = dir + ": cannot create (" + std::strerror(errno) + ")";
		return false;
	}
	return true;
}

/* The settings of the stack's images. */
std::vector<ExposureSettings> stack_settings(const Options &o)
{
	std::vector<ExposureSettings> settings;
	for (std::size_t k = 0; k < o.exposures_s.size(); k++) {
		ExposureSettings s;
		s.exposure_us = o.exposures_s[k] * 1e6;
		s.gain_db = o.gains_db.size() == 1 ? o.gains_db[0]
			    : o.gains_db.empty()     ? 0.0
						     : o.gains_db[k];
		settings.push_back(s);
	}
	return settings;
}

int run(const Options &o)
{
	std::string error;
	std::unique_ptr<sim::SceneSource> scene = sim::SceneSource::open(o.scene, &error);
	if (!scene) {
		std::fprintf(stderr, "ae-make-stack: cannot open scene '%s': %s\n", o.scene.c_str(),
			     error.c_str());
		return kExitFailure;
	}
	sim::MotionPath motion;
	if (o.sequence > 1 && !sim::MotionPath::parse(o.motion, &motion, &error)) {
		std::fprintf(stderr, "ae-make-stack: bad --motion: %s\n", error.c_str());
		return kExitFailure;
	}
	sim::FrameRenderer r(std::shared_ptr<const sim::SceneSource>(std::move(scene)));
	r.set_format({o.format, o.width, o.height});
	sim::SensorParameters p;
	p.response = o.response;
	p.bit_depth = o.bit_depth;
	r.set_sensor(p);
	r.set_motion(motion);

	if (!make_dir(o.out, &error)) {
		std::fprintf(stderr, "ae-make-stack: %s\n", error.c_str());
		return kExitFailure;
	}
	const std::string header = "ae-make-stack --scene " + o.scene + ", response " +
				   sim::response_curve_name(o.response);
	for (int n = 0; n < o.sequence; n++) {
		const std::string dir = o.sequence > 1 ? o.out + "/" + std::to_string(n) : o.out;
		if (!make_dir(dir, &error) ||
		    !sim::write_stack(dir, sim::render_stack(r, stack_settings(o),
							      static_cast<std::uint64_t>(n),
							      static_cast<std::uint32_t>(o.seed)),
				      header, &error)) {
			std::fprintf(stderr, "ae-make-stack: %s\n", error.c_str());
			return kExitFailure;
		}
	}
	std::fprintf(stderr, "ae-make-stack: %zu images x %d instant(s) in %s\n",
		     o.exposures_s.size(), o.sequence, o.out.c_str());
	return kExitOk;
}

} /* namespace */

int main(int argc, char **argv)
{
	Options o;
	auto bad = [](const std::string &what) {
		std::fprintf(stderr, "ae-make-stack: %s\n", what.c_str());
		usage(stderr);
		return kExitUsage;
	};
	for (int i = 1; i < argc; i++) {
		const std::string arg = argv[i];
		if (arg == "--help" || arg == "-h") {
			usage(stdout);
			return kExitOk;
		}
		if (i + 1 >= argc)
			return bad("missing value for " + arg);
		const std::string v = argv[++i];
		auto need_int = [&](int lo, int hi, int *out) {
			return cli::parse_int(v, out) && *out >= lo && *out <= hi;
		};
		bool ok = true;
		if (arg == "--scene")
			o.scene = v;
		else if (arg == "--exposures")
			ok = cli::parse_double_list(v, 1e-9, 100.0, &o.exposures_s);
		else if (arg == "--gains")
			ok = cli::parse_double_list(v, 0.0, 60.0, &o.gains_db);
		else if (arg == "--out")
			o.out = v;
		else if (arg == "--format") {
			if (v == "gray8")
				o.format = sim::OutputFormat::Gray8;
			else if (v == "gray16")
				o.format = sim::OutputFormat::Gray16;
			else if (v == "bgr24")
				o.format = sim::OutputFormat::Bgr24;
			else
				ok = false;
		} else if (arg == "--bit-depth")
			ok = need_int(1, 16, &o.bit_depth);
		else if (arg == "--response") {
			if (v == "linear")
				o.response = sim::ResponseCurve::Linear;
			else if (v == "gamma")
				o.response = sim::ResponseCurve::Gamma;
			else if (v == "srgb")
				o.response = sim::ResponseCurve::Srgb;
			else
				ok = false;
		} else if (arg == "--width")
			ok = need_int(16, 8192, &o.width);
		else if (arg == "--height")
			ok = need_int(16, 8192, &o.height);
		else if (arg == "--seed")
			ok = need_int(0, 1 << 30, &o.seed);
		else if (arg == "--sequence")
			ok = need_int(1, 10000, &o.sequence);
		else if (arg == "--motion")
			o.motion = v;
		else
			return bad("unknown option '" + arg + "'");
		if (!ok)
			return bad("bad value '" + v + "' for " + arg);
	}
	if (o.exposures_s.empty())
		return bad("--exposures is required");
	if (o.out.empty())
		return bad("--out is required");
	if (o.gains_db.size() > 1 && o.gains_db.size() != o.exposures_s.size())
		return bad("--gains needs one value or one per exposure");
	return run(o);
}
