/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * ae-gamma-reference: the fast path of Shim's method (320-px working image,
 * fused γ sweep) side by side with a straightforward full-resolution OpenCV
 * reference of the same formula, on the procedural room and the shared HDR
 * scenes rendered at 1280×800 (under-, well- and over-exposed). Prints both
 * γ̂ per frame and the time of each path, and the range of the reference's
 * own γ̂ over kNoiseDraws sensor-noise draws of the same frame (how far it
 * is repeatable at all); exits 1 when any γ̂ differs by more than 0.02
 * (issue 3 asks for ±0.02), 2 on bad usage.
 *
 *   ae-gamma-reference [SHARED_DATA_DIR]
 */

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "autoexposure/gamma_controller.h"
#include "autoexposure/metrics/gradient_information.h"
#include "autoexposure/metrics/working_image.h"
#include "autoexposure/sim/frame_renderer.h"
#include "autoexposure/sim/scene_source.h"

using namespace autoexposure;
namespace sim = autoexposure::sim;

namespace {

/*
 * Full resolution, one pass per γ, a double log per pixel; with @p stride > 1
 * the mean is taken over every stride-th pixel of every stride-th row only
 * (the Sobel still at full resolution): does sampling keep γ̂?
 */
double reference_metric(const cv::Mat &luma01, double gamma, const GradientInformationParams &p,
			int stride = 1)
{
	cv::Mat powered, gx, gy, magnitude;
	cv::pow(luma01, gamma, powered);
	cv::Sobel(powered, gx, CV_32F, 1, 0, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
	cv::Sobel(powered, gy, CV_32F, 0, 1, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
	cv::magnitude(gx, gy, magnitude);
	const double norm = std::log(p.lambda * (1.0 - p.delta) + 1.0);
	double sum = 0.0;
	long samples = 0;
	for (int y = stride / 2; y < magnitude.rows; y += stride)
		for (int x = stride / 2; x < magnitude.cols; x += stride) {
			const double m = magnitude.at<float>(y, x) / (4.0 * std::sqrt(2.0));
			samples++;
			if (m >= p.delta)
				sum += std::log(p.lambda * (m - p.delta) + 1.0) / norm;
		}
	return sum / static_cast<double>(samples);
}

double seconds_since(std::chrono::steady_clock::time_point t0)
{
	return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct SceneCase {
	const char *name;
	const char *relative_path; /* nullptr: builtin:default */
};

const SceneCase kScenes[] = {
	{"builtin", nullptr},
	{"Desk", "hdr/openexr/ScanLines/Desk.exr"},
	{"StillLife", "hdr/openexr/ScanLines/StillLife.exr"},
	{"MtTamWest", "hdr/openexr/ScanLines/MtTamWest.exr"},
	{"StageEnvLatLong", "hdr/openexr/MultiResolution/StageEnvLatLong.exr"},
	{"bridge", "hdr/polyhaven/bridge.exr"},
	{"studio", "hdr/polyhaven/studio.exr"},
};

/* Noise draws of each frame the reference's γ̂ is repeated on. */
constexpr int kNoiseDraws = 5;

} /* namespace */

int main(int argc, char **argv)
{
	if (argc > 2) {
		std::fprintf(stderr, "usage: ae-gamma-reference [SHARED_DATA_DIR]\n");
		return 2;
	}
	const char *data = argc == 2 ? argv[1] : std::getenv("AE_SHARED_DATA");
	const GradientInformationParams p;
	const std::vector<double> &gammas = GammaController::anchors();
	double fast_s = 0.0, fast_full_s = 0.0, ref_s = 0.0, worst = 0.0, worst_sampled = 0.0,
	       worst_draws = 0.0, worst_full = 0.0;
	int beyond_limit = 0;
	int compared = 0;
	for (const SceneCase &sc : kScenes) {
		std::string spec = "builtin:default";
		if (sc.relative_path) {
			if (!data)
				continue;
			spec = std::string(data) + "/" + sc.relative_path;
		}
		std::string error;
		std::shared_ptr<const sim::SceneSource> scene = sim::SceneSource::open(spec, &error);
		if (!scene) {
			if (sc.relative_path)
				continue; /* the shared data is optional */
			std::fprintf(stderr, "ae-gamma-reference: %s\n", error.c_str());
			return 1;
		}
		sim::FrameRenderer renderer(scene);
		renderer.set_format({sim::OutputFormat::Gray8, 1280, 800});
		renderer.set_seed(3);
		std::vector<std::uint8_t> pixels(1280 * 800);
		/* Under-, well- and over-exposed frames of each scene. */
		for (double exposure_us : {1000.0, 10000.0, 60000.0}) {
			sim::FrameRequest req;
			req.settings.exposure_us = exposure_us;
			req.settings.focus = 0.5;
			renderer.render(req, pixels.data(), 1280);
			const ImageView view = ImageView::gray8(pixels.data(), 1280, 800, 1280);

			auto t0 = std::chrono::steady_clock::now();
			WorkingImage w;
			make_working_image(view, 320, &w);
			const double fast = GammaController::best_gamma(
				gammas, gradient_information_gamma(w.luma, gammas, p));
			fast_s += seconds_since(t0);

			/* The same fast path on the whole 1280×800 image (working-width 0). */
			t0 = std::chrono::steady_clock::now();
			WorkingImage whole;
			make_working_image(view, 0, &whole);
			const double fast_full = GammaController::best_gamma(
				gammas, gradient_information_gamma(whole.luma, gammas, p));
			fast_full_s += seconds_since(t0);

			t0 = std::chrono::steady_clock::now();
			cv::Mat full(800, 1280, CV_8U, pixels.data()), full01;
			full.convertTo(full01, CV_32F, 1.0 / 255.0);
			std::vector<double> m;
			for (double g : gammas)
				m.push_back(reference_metric(full01, g, p));
			const double reference = GammaController::best_gamma(gammas, m);
			ref_s += seconds_since(t0);

			std::vector<double> sampled_m;
			for (double g : gammas)
				sampled_m.push_back(reference_metric(full01, g, p, 4));
			const double sampled = GammaController::best_gamma(gammas, sampled_m);

			/* The same frame with other sensor noise (frame indices 1 ..). */
			double lo = reference, hi = reference;
			for (int k = 1; k < kNoiseDraws; k++) {
				sim::FrameRequest other = req;
				other.index = static_cast<std::uint64_t>(k);
				std::vector<std::uint8_t> again(pixels.size());
				renderer.render(other, again.data(), 1280);
				cv::Mat again01;
				cv::Mat(800, 1280, CV_8U, again.data()).convertTo(again01, CV_32F, 1.0 / 255.0);
				std::vector<double> mk;
				for (double g : gammas)
					mk.push_back(reference_metric(again01, g, p));
				const double gk = GammaController::best_gamma(gammas, mk);
				lo = std::min(lo, gk);
				hi = std::max(hi, gk);
			}

			std::printf("%-16s %6.0f µs  γ̂ fast %.3f  fast at full size %.3f  reference %.3f"
				    "  sampled 1/16 %.3f  reference over %d noise draws %.3f–%.3f\n",
				    sc.name, exposure_us, fast, fast_full, reference, sampled, kNoiseDraws,
				    lo, hi);
			worst_full = std::max(worst_full, std::fabs(fast_full - reference));
			worst_draws = std::max(worst_draws, hi - lo);
			beyond_limit += hi - lo > 0.02 ? 1 : 0;
			worst = std::max(worst, std::fabs(fast - reference));
			worst_sampled = std::max(worst_sampled, std::fabs(sampled - reference));
			compared++;
		}
	}
	std::printf("per frame: fast %.3f ms, reference %.3f ms, ratio %.3f (side by side, %d frames)\n",
		    1e3 * fast_s / compared, 1e3 * ref_s / compared, fast_s / ref_s, compared);
	std::printf("fast path at full size: %.3f ms per frame, ratio to the reference %.3f\n",
		    1e3 * fast_full_s / compared, fast_full_s / ref_s);
	std::printf("largest |γ̂ fast − γ̂ reference|: %.3f (limit 0.02)\n", worst);
	std::printf("largest |γ̂ fast at full size − γ̂ reference|: %.4f\n", worst_full);
	std::printf("largest |γ̂ sampled 1/16 − γ̂ reference|: %.3f\n", worst_sampled);
	std::printf("largest range of the reference's own γ̂ over %d noise draws: %.3f "
		    "(over 0.02 on %d of %d frames)\n",
		    kNoiseDraws, worst_draws, beyond_limit, compared);
	return worst <= 0.02 ? 0 : 1;
}
