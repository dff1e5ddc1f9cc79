/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "autoexposure/tags/tag_detector.h"

namespace autoexposure::tags {

namespace {

void plot(cv::Mat &p, int x, int y, std::uint8_t v)
{
	if (x >= 0 && y >= 0 && x < p.cols && y < p.rows)
		p.ptr<std::uint8_t>(y)[x] = v;
}

void fill_rect(cv::Mat &p, int x0, int y0, int w, int h, std::uint8_t v)
{
	for (int y = y0; y < y0 + h; y++)
		for (int x = x0; x < x0 + w; x++)
			plot(p, x, y, v);
}

/* A Bresenham line of @p thickness × @p thickness dots, centred on the path. */
void draw_line(cv::Mat &p, double fx0, double fy0, double fx1, double fy1, int thickness,
	       std::uint8_t v)
{
	const double limit = 1e6; /* keeps the integer walk finite for wild corners */
	int x0 = static_cast<int>(std::lround(std::clamp(fx0, -limit, limit)));
	int y0 = static_cast<int>(std::lround(std::clamp(fy0, -limit, limit)));
	const int x1 = static_cast<int>(std::lround(std::clamp(fx1, -limit, limit)));
	const int y1 = static_cast<int>(std::lround(std::clamp(fy1, -limit, limit)));
	const int dx = std::abs(x1 - x0), sx = x0 < x1 ? 1 : -1;
	const int dy = -std::abs(y1 - y0), sy = y0 < y1 ? 1 : -1;
	int err = dx + dy;
	const int half = thickness / 2;
	for (;;) {
		fill_rect(p, x0 - half, y0 - half, thickness, thickness, v);
		if (x0 == x1 && y0 == y1)
			break;
		const int e2 = 2 * err;
		if (e2 >= dy) {
			err += dy;
			x0 += sx;
		}
		if (e2 <= dx) {
			err += dx;
			y0 += sy;
		}
	}
}

/* 3×5 digits, rows top to bottom, 3 bits each (MSB = left). */
constexpr std::uint16_t kDigits[10] = {
	0x7B6F, 0x2C97, 0x73E7, 0x73CF, 0x5BC9, 0x79CF, 0x79EF, 0x7249, 0x7BEF, 0x7BCF,
};

void draw_number(cv::Mat &p, int value, int cx, int cy)
{
	const std::string text = std::to_string(value);
	const int scale = 2, glyph_w = 3 * scale, glyph_h = 5 * scale, gap = scale;
	const int w = static_cast<int>(text.size()) * (glyph_w + gap) - gap;
	const int x0 = cx - w / 2, y0 = cy - glyph_h / 2;
	fill_rect(p, x0 - gap, y0 - gap, w + 2 * gap, glyph_h + 2 * gap, 0);
	for (std::size_t i = 0; i < text.size(); i++) {
		if (text[i] < '0' || text[i] > '9')
			continue;
		const std::uint16_t bits = kDigits[text[i] - '0'];
		const int gx = x0 + static_cast<int>(i) * (glyph_w + gap);
		for (int r = 0; r < 5; r++)
			for (int c = 0; c < 3; c++)
				if (bits & (1u << (14 - (r * 3 + c))))
					fill_rect(p, gx + c * scale, y0 + r * scale, scale, scale, 255);
	}
}

} /* namespace */

void draw_tag_overlay(cv::Mat &y, const TagDetection &t)
{
	if (y.empty() || y.type() != CV_8UC1)
		return;
	/* White on a black rim: visible on the tag's black border and on white. */
	for (std::uint8_t v : {std::uint8_t{0}, std::uint8_t{255}})
		for (int i = 0; i < 4; i++) {
			const int j = (i + 1) % 4;
			draw_line(y, t.corners[2 * i], t.corners[2 * i + 1], t.corners[2 * j],
				  t.corners[2 * j + 1], v == 0 ? 3 : 1, v);
		}
	/* The first corner, so the orientation shows: black in a white rim. */
	const int cx = static_cast<int>(std::lround(std::clamp(t.corners[0], -1e6, 1e6)));
	const int cy = static_cast<int>(std::lround(std::clamp(t.corners[1], -1e6, 1e6)));
	fill_rect(y, cx - 3, cy - 3, 7, 7, 255);
	fill_rect(y, cx - 2, cy - 2, 5, 5, 0);
	draw_number(y, t.id, static_cast<int>(std::lround(std::clamp(t.center[0], -1e6, 1e6))),
		    static_cast<int>(std::lround(std::clamp(t.center[1], -1e6, 1e6))));
}

} /* namespace autoexposure::tags */
