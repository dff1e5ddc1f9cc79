/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * Render cost per frame of the builtin room, one thread, median of 15
 * frames after a warm-up frame: steady focus, and a new focus every frame
 * (the defocus redone each time). Usage: bench_sim_render LABEL.
 * Built on its own (not a test) so that an older tree's sources can be
 * compiled with it for a before/after comparison (docs/performance.md).
 */
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <vector>
#include <opencv2/core.hpp>
#include "autoexposure/sim/frame_renderer.h"
#include "autoexposure/sim/procedural_room_scene.h"
using namespace autoexposure::sim;
int main(int argc, char **argv)
{
	cv::setNumThreads(1);
	struct Case { OutputFormat f; int w, h; bool sweep; const char *name; } cases[] = {
		{ OutputFormat::Gray8, 640, 480, false, "gray8_640x480" },
		{ OutputFormat::Bgr24, 640, 480, false, "bgr_640x480" },
		{ OutputFormat::Gray8, 640, 480, true, "gray8_640x480_focus_sweep" },
		{ OutputFormat::Gray8, 1280, 800, false, "gray8_1280x800" },
		{ OutputFormat::Gray8, 1280, 800, true, "gray8_1280x800_focus_sweep" },
		{ OutputFormat::Bgr24, 1280, 800, false, "bgr_1280x800" },
	};
	for (const Case &c : cases) {
		FrameRenderer r(std::make_shared<ProceduralRoomScene>());
		r.set_format({ c.f, c.w, c.h });
		std::vector<std::uint8_t> buf(r.row_bytes() * c.h);
		FrameRequest req;
		req.settings = { 10000.0, 0.0, 0.5 };
		r.render(req, buf.data(), r.row_bytes());
		std::vector<double> ms;
		for (int i = 1; i <= 15; i++) {
			req.index = i;
			req.time_s = i / 30.0;
			req.settings = { 10000.0 + i, 0.0, c.sweep ? 0.2 + 0.01 * i : 0.5 };
			auto t0 = std::chrono::steady_clock::now();
			r.render(req, buf.data(), r.row_bytes());
			ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
		}
		std::nth_element(ms.begin(), ms.begin() + 7, ms.end());
		std::printf("%s %s: median %.2f ms\n", argc > 1 ? argv[1] : "", c.name, ms[7]);
	}
}
