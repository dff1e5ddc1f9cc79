/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/procedural_room_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "autoexposure/sim/illumination_script.h"

namespace autoexposure::sim {

namespace {

struct Rgb {
	float r, g, b;
};

Rgb operator*(const Rgb &c, float k) { return { c.r * k, c.g * k, c.b * k }; }
Rgb operator+(const Rgb &a, const Rgb &b) { return { a.r + b.r, a.g + b.g, a.b + b.b }; }

constexpr Rgb kWhite{ 1.0f, 1.0f, 1.0f };
constexpr Rgb kSkyTint{ 0.85f, 1.0f, 1.15f };
constexpr Rgb kFoliage{ 0.55f, 1.0f, 0.45f };
constexpr Rgb kWarm{ 1.0f, 0.82f, 0.55f };   /* incandescent lamp */
constexpr Rgb kPlaster{ 1.0f, 0.97f, 0.9f };
constexpr Rgb kWood{ 1.0f, 0.72f, 0.45f };

/* Value noise on an integer lattice, smooth-stepped: a cheap, resolution-free texture. */
float lattice(int x, int y, std::uint32_t salt)
{
	std::uint32_t h = static_cast<std::uint32_t>(x) * 0x8da6b343u ^
			  static_cast<std::uint32_t>(y) * 0xd8163841u ^ salt * 0xcb1ab31fu;
	h ^= h >> 16;
	h *= 0x7feb352du;
	h ^= h >> 15;
	h *= 0x846ca68bu;
	h ^= h >> 16;
	return static_cast<float>(h >> 8) * (1.0f / 16777216.0f);
}

float value_noise(double x, double y, std::uint32_t salt)
{
	const double fx = std::floor(x), fy = std::floor(y);
	const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
	float tx = static_cast<float>(x - fx), ty = static_cast<float>(y - fy);
	tx = tx * tx * (3.0f - 2.0f * tx);
	ty = ty * ty * (3.0f - 2.0f * ty);
	const float a = lattice(ix, iy, salt), b = lattice(ix + 1, iy, salt);
	const float c = lattice(ix, iy + 1, salt), d = lattice(ix + 1, iy + 1, salt);
	return a + (b - a) * tx + (c - a) * ty + (a - b - c + d) * tx * ty;
}

/* Four octaves of value noise, in [0,1]. */
float fbm(double x, double y, std::uint32_t salt)
{
	float sum = 0.0f, amplitude = 0.5f;
	for (int octave = 0; octave < 4; octave++) {
		sum += amplitude * value_noise(x, y, salt + octave);
		x *= 2.0;
		y *= 2.0;
		amplitude *= 0.5f;
	}
	return sum / 0.9375f;
}

float smoothstep(float e0, float e1, float x)
{
	float t = std::min(1.0f, std::max(0.0f, (x - e0) / (e1 - e0)));
	return t * t * (3.0f - 2.0f * t);
}

struct Box {
	double x0, y0, x1, y1;
	bool contains(double x, double y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
};

/* The room, in frame heights: X centred, Y down from the top. */
const Box kWindow{ -0.52, 0.10, -0.18, 0.50 };
const double kWindowFrame = 0.018, kMullion = 0.006;
const double kHorizonY = 0.42;
const Box kDoor{ 0.40, 0.12, 0.62, 0.70 };
const double kDoorFrame = 0.022;
const double kFloorY = 0.70, kBaseboardY = 0.675;
const Box kTableTop{ -0.40, 0.575, 0.32, 0.60 };
const Box kLegLeft{ -0.385, 0.60, -0.36, 0.80 };
const Box kLegRight{ 0.285, 0.60, 0.31, 0.80 };
const Box kUnderTable{ -0.40, 0.60, 0.32, 0.82 };
const Box kPicture{ -0.10, 0.16, 0.08, 0.34 };
const double kLampX = 0.18, kShadeTop = 0.36, kShadeBottom = 0.45;
const Box kLampBase{ 0.15, 0.56, 0.21, 0.575 };
const Box kLampStem{ 0.176, 0.45, 0.184, 0.56 };

/* Radiance of the visible bright sources (relative to mid grey 0.18). */
constexpr float kSkyRadiance = 45.0f;   /* ≈ 8 stops over mid grey */
constexpr float kCloudRadiance = 150.0f;
constexpr float kBulbRadiance = 4000.0f;
constexpr float kShadeGlow = 15.0f;
constexpr float kSunPatchIrradiance = 12.0f;

/* Daylight reaching the room's surfaces, falling off away from the window. */
float daylight_irradiance(double X, double Y)
{
	const double dx = X - (kWindow.x0 + kWindow.x1) / 2, dy = Y - (kWindow.y0 + kWindow.y1) / 2;
	return 0.22f + 0.9f * static_cast<float>(std::exp(-std::sqrt(dx * dx + dy * dy) / 0.35));
}

/* The lamp's light on surfaces, the shade stopping most of it going up. */
float lamp_irradiance(double X, double Y)
{
	const double dx = X - kLampX, dy = Y - kShadeBottom, h2 = 0.1 * 0.1;
	float e = static_cast<float>(1.2 * h2 / (dx * dx + dy * dy + h2));
	return e * (0.15f + 0.85f * smoothstep(static_cast<float>(kShadeTop),
					       static_cast<float>(kShadeBottom) + 0.02f,
					       static_cast<float>(Y)));
}

bool in_shade(double X, double Y)
{
	if (Y < kShadeTop || Y >= kShadeBottom)
		return false;
	const double t = (Y - kShadeTop) / (kShadeBottom - kShadeTop);
	return std::fabs(X - kLampX) < 0.035 + t * 0.02;
}

bool in_bulb(double X, double Y)
{
	const double dx = (X - kLampX) / 0.014, dy = (Y - (kShadeBottom + 0.004)) / 0.010;
	return dx * dx + dy * dy < 1.0 && Y >= kShadeBottom;
}

/* What is seen through the window: sky with clouds over a line of trees. */
Rgb outside(double X, double Y)
{
	const double treeline = kHorizonY - 0.03 * value_noise(X * 30.0, 0.0, 11) -
				0.02 * value_noise(X * 90.0, 0.0, 12);
	if (Y > treeline)
		return kFoliage * (2.0f + 4.0f * fbm(X * 60.0, Y * 60.0, 13));
	const float gradient = static_cast<float>(0.6 + 0.4 * (Y - kWindow.y0) / (kHorizonY - kWindow.y0));
	const float cloud = smoothstep(0.45f, 0.75f, fbm(X * 5.0, Y * 10.0, 14));
	return kSkyTint * (kSkyRadiance * gradient * (1.0f - cloud)) + kWhite * (kCloudRadiance * cloud);
}

/* The dark corridor beyond the open door: the darkest textured area. */
Rgb corridor(double X, double Y)
{
	return kPlaster * (0.0008f + 0.002f * fbm(X * 20.0, Y * 20.0, 21));
}

float plaster_albedo(double X, double Y)
{
	return 0.5f + 0.14f * (fbm(X * 40.0, Y * 40.0, 31) - 0.5f);
}

float wood_albedo(double X, double Y)
{
	return 0.3f * (0.75f + 0.5f * fbm(X * 4.0, Y * 80.0, 41));
}

/* Floor planks 0.035 high, joints staggered per row, dark gaps between. */
float floor_albedo(double X, double Y)
{
	const double row = std::floor((Y - kFloorY) / 0.035);
	const double v = (Y - kFloorY) / 0.035 - row;
	const double offset = lattice(static_cast<int>(row), 0, 51) * 0.3;
	const double u = (X + offset) / 0.3;
	if (v < 0.06 || u - std::floor(u) < 0.01)
		return 0.04f;
	return wood_albedo(X + offset * 7.0, Y) * (0.85f + 0.3f * lattice(static_cast<int>(std::floor(u)), static_cast<int>(row), 52));
}

bool in_sun_patch(double X, double Y)
{
	if (Y < 0.76 || Y > 0.93)
		return false;
	const double x = X - (Y - 0.76) * 0.9;
	/* The mullion's shadow splits the patch. */
	return x >= -0.50 && x < -0.20 && std::fabs(x + 0.35) > 0.008;
}

/* Radiance of the point (X, Y) from daylight and from the lamp. */
void shade_point(double X, double Y, Rgb *day, Rgb *lamp)
{
	*lamp = { 0.0f, 0.0f, 0.0f };
	const float e_day = daylight_irradiance(X, Y);
	const float e_lamp = lamp_irradiance(X, Y);

	/* Front to back: lamp, table, picture, window and door, wall, floor. */
	if (in_bulb(X, Y)) {
		*day = kWhite * (0.8f * e_day);
		*lamp = kWarm * kBulbRadiance;
		return;
	}
	if (in_shade(X, Y)) {
		*day = kPlaster * (0.7f * e_day);
		*lamp = kWarm * (kShadeGlow * (0.8f + 0.4f * fbm(X * 50.0, Y * 50.0, 61)));
		return;
	}
	if (kLampBase.contains(X, Y) || kLampStem.contains(X, Y)) {
		*day = kWhite * (0.06f * e_day);
		*lamp = kWhite * (0.06f * e_lamp);
		return;
	}
	if (kTableTop.contains(X, Y) || kLegLeft.contains(X, Y) || kLegRight.contains(X, Y)) {
		/* The top's front edge faces the room; the legs are in the table's shadow. */
		const float lit = kTableTop.contains(X, Y) ? 1.0f : 0.25f;
		const float a = wood_albedo(X, Y) * lit;
		*day = kWood * (a * e_day);
		*lamp = kWarm * (a * e_lamp);
		return;
	}

	const bool under_table = kUnderTable.contains(X, Y);
	const float shadow = under_table ? 0.03f : 1.0f;

	if (kWindow.contains(X, Y)) {
		const bool frame = X < kWindow.x0 + kWindowFrame || X >= kWindow.x1 - kWindowFrame ||
				   Y < kWindow.y0 + kWindowFrame || Y >= kWindow.y1 - kWindowFrame ||
				   std::fabs(X - (kWindow.x0 + kWindow.x1) / 2) < kMullion ||
				   std::fabs(Y - 0.30) < kMullion;
		if (frame) {
			/* Painted frame, lit from outside and in. */
			*day = kWhite * (0.8f * (e_day + 1.5f));
			*lamp = kWarm * (0.8f * e_lamp);
		} else {
			*day = outside(X, Y);
		}
		return;
	}
	if (kDoor.contains(X, Y)) {
		const bool frame = X < kDoor.x0 + kDoorFrame || X >= kDoor.x1 - kDoorFrame ||
				   Y < kDoor.y0 + kDoorFrame;
		if (frame) {
			const float a = wood_albedo(Y, X);
			*day = kWood * (a * e_day);
			*lamp = kWarm * (a * e_lamp);
		} else {
			*day = corridor(X, Y);
		}
		return;
	}
	if (kPicture.contains(X, Y)) {
		/* A framed 6×6 checkerboard print: sharp edges for focus metrics. */
		const double border = 0.01;
		float a = 0.04f;
		if (X >= kPicture.x0 + border && X < kPicture.x1 - border &&
		    Y >= kPicture.y0 + border && Y < kPicture.y1 - border) {
			const int cx = static_cast<int>((X - kPicture.x0 - border) / ((kPicture.x1 - kPicture.x0 - 2 * border) / 6));
			const int cy = static_cast<int>((Y - kPicture.y0 - border) / ((kPicture.y1 - kPicture.y0 - 2 * border) / 6));
			a = (cx + cy) % 2 ? 0.05f : 0.85f;
		}
		*day = kWhite * (a * e_day);
		*lamp = kWarm * (a * e_lamp);
		return;
	}
	if (Y < kFloorY) {
		const bool baseboard = Y >= kBaseboardY;
		const float a = baseboard ? 0.15f : plaster_albedo(X, Y);
		*day = kPlaster * (a * e_day * shadow);
		*lamp = kWarm * (a * e_lamp * shadow * shadow);
		return;
	}

	const float a = floor_albedo(X, Y);
	const float sun = in_sun_patch(X, Y) ? kSunPatchIrradiance : 0.0f;
	*day = kWood * (a * (e_day * shadow + sun));
	*lamp = kWarm * (a * e_lamp * shadow * shadow);
}

/*
 * Distances from the camera, metres. The room is a shallow set around the
 * back wall, where focus 0.5 is sharp: all of it stays within 1/78
 * dioptre of the wall, inside the lens' depth of field at focus 0.5 (the
 * paper set its aperture for the deepest depth of field), so only objects
 * brought nearer (the box) need refocusing.
 */
constexpr float kWallDepthM = 2.0f;
constexpr float kLampDepthM = 1.95f;
constexpr float kTableDepthM = 1.95f;
constexpr float kCorridorDepthM = 2.05f;
constexpr float kOutsideDepthM = 2.05f;
constexpr float kFloorNearDepthM = 1.95f; /* at the bottom of the view */

/* The depth of the point (X, Y), in the front-to-back order of shade_point. */
float depth_point(double X, double Y)
{
	if (in_bulb(X, Y) || in_shade(X, Y) || kLampBase.contains(X, Y) || kLampStem.contains(X, Y))
		return kLampDepthM;
	if (kTableTop.contains(X, Y) || kLegLeft.contains(X, Y) || kLegRight.contains(X, Y))
		return kTableDepthM;
	if (kWindow.contains(X, Y)) {
		const bool glass = X >= kWindow.x0 + kWindowFrame && X < kWindow.x1 - kWindowFrame &&
				   Y >= kWindow.y0 + kWindowFrame && Y < kWindow.y1 - kWindowFrame &&
				   std::fabs(X - (kWindow.x0 + kWindow.x1) / 2) >= kMullion &&
				   std::fabs(Y - 0.30) >= kMullion;
		return glass ? kOutsideDepthM : kWallDepthM;
	}
	if (kDoor.contains(X, Y)) {
		const bool frame = X < kDoor.x0 + kDoorFrame || X >= kDoor.x1 - kDoorFrame ||
				   Y < kDoor.y0 + kDoorFrame;
		return frame ? kWallDepthM : kCorridorDepthM;
	}
	if (Y < kFloorY)
		return kWallDepthM;
	/* A ground plane: 1/z grows linearly down the image. */
	const double t = (Y - kFloorY) / (1.0 - kFloorY);
	return static_cast<float>(1.0 / (1.0 / kWallDepthM + t * (1.0 / kFloorNearDepthM - 1.0 / kWallDepthM)));
}

/* The straight edges of the room, in room units (X centred, Y down, frame heights). */
struct RoomLine {
	double x0, y0, x1, y1;
};

void add_box(const Box &b, std::vector<RoomLine> *out)
{
	out->push_back({ b.x0, b.y0, b.x1, b.y0 });
	out->push_back({ b.x1, b.y0, b.x1, b.y1 });
	out->push_back({ b.x1, b.y1, b.x0, b.y1 });
	out->push_back({ b.x0, b.y1, b.x0, b.y0 });
}

/* A horizontal line at @p y from @p x0 to @p x1 except where [a, b) interrupts it. */
void add_horizontal_around(double y, double x0, double x1, double a, double b,
			   std::vector<RoomLine> *out)
{
	if (a > x0)
		out->push_back({ x0, y, std::min(a, x1), y });
	if (b < x1)
		out->push_back({ std::max(b, x0), y, x1, y });
}

std::vector<RoomLine> room_lines(double x_min, double x_max)
{
	std::vector<RoomLine> l;
	/* Window: outer frame, glass edges, mullion and transom. */
	add_box(kWindow, &l);
	const Box glass{ kWindow.x0 + kWindowFrame, kWindow.y0 + kWindowFrame,
			 kWindow.x1 - kWindowFrame, kWindow.y1 - kWindowFrame };
	add_box(glass, &l);
	const double mx = (kWindow.x0 + kWindow.x1) / 2;
	for (double dx : { -kMullion, kMullion })
		l.push_back({ mx + dx, glass.y0, mx + dx, glass.y1 });
	for (double dy : { -kMullion, kMullion })
		l.push_back({ glass.x0, 0.30 + dy, glass.x1, 0.30 + dy });

	/* Door: frame outside and in, the threshold. */
	l.push_back({ kDoor.x0, kDoor.y1, kDoor.x0, kDoor.y0 });
	l.push_back({ kDoor.x0, kDoor.y0, kDoor.x1, kDoor.y0 });
	l.push_back({ kDoor.x1, kDoor.y0, kDoor.x1, kDoor.y1 });
	l.push_back({ kDoor.x0 + kDoorFrame, kDoor.y1, kDoor.x0 + kDoorFrame, kDoor.y0 + kDoorFrame });
	l.push_back({ kDoor.x0 + kDoorFrame, kDoor.y0 + kDoorFrame, kDoor.x1 - kDoorFrame, kDoor.y0 + kDoorFrame });
	l.push_back({ kDoor.x1 - kDoorFrame, kDoor.y0 + kDoorFrame, kDoor.x1 - kDoorFrame, kDoor.y1 });

	/* Picture: the frame, the grid lines, and the inner border where a light cell meets it. */
	add_box(kPicture, &l);
	const double border = 0.01;
	const Box cells{ kPicture.x0 + border, kPicture.y0 + border, kPicture.x1 - border, kPicture.y1 - border };
	const double cw = (cells.x1 - cells.x0) / 6, ch = (cells.y1 - cells.y0) / 6;
	for (int i = 1; i < 6; i++) {
		l.push_back({ cells.x0 + i * cw, cells.y0, cells.x0 + i * cw, cells.y1 });
		l.push_back({ cells.x0, cells.y0 + i * ch, cells.x1, cells.y0 + i * ch });
	}
	for (int i = 0; i < 6; i++) {
		/* Cell (cx, cy) is light when cx + cy is even. */
		if (i % 2 == 0) {
			l.push_back({ cells.x0, cells.y0 + i * ch, cells.x0, cells.y0 + (i + 1) * ch });
			l.push_back({ cells.x0 + i * cw, cells.y0, cells.x0 + (i + 1) * cw, cells.y0 });
		} else {
			l.push_back({ cells.x1, cells.y0 + i * ch, cells.x1, cells.y0 + (i + 1) * ch });
			l.push_back({ cells.x0 + i * cw, cells.y1, cells.x0 + (i + 1) * cw, cells.y1 });
		}
	}

	/* Table top, legs, and the shadow under the table. */
	add_box(kTableTop, &l);
	for (const Box &leg : { kLegLeft, kLegRight }) {
		l.push_back({ leg.x0, leg.y0, leg.x0, leg.y1 });
		l.push_back({ leg.x1, leg.y0, leg.x1, leg.y1 });
		l.push_back({ leg.x0, leg.y1, leg.x1, leg.y1 });
	}
	/* The sun patch lights the floor under the table: its shadow's edges stop there. */
	const double sun_top = 0.76, shear_per_y = 0.9;
	l.push_back({ kUnderTable.x0, kUnderTable.y0, kUnderTable.x0, sun_top });
	l.push_back({ kUnderTable.x1, kUnderTable.y0, kUnderTable.x1, kUnderTable.y1 });
	const double sun_shift = (kUnderTable.y1 - sun_top) * shear_per_y;
	add_horizontal_around(kUnderTable.y1, kUnderTable.x0, kUnderTable.x1, -0.50 + sun_shift,
			      -0.20 + sun_shift, &l);

	/* The dark gaps between plank rows, except in the table's shadow. */
	for (int row = 1; kFloorY + (row + 0.03) * 0.035 < 1.0; row++) {
		const double y = kFloorY + (row + 0.03) * 0.035;
		if (y < kUnderTable.y1)
			add_horizontal_around(y, x_min, x_max, kUnderTable.x0, kUnderTable.x1, &l);
		else
			l.push_back({ x_min, y, x_max, y });
	}

	/* Lamp: base, stem and shade. */
	add_box(kLampBase, &l);
	l.push_back({ kLampStem.x0, kLampStem.y0, kLampStem.x0, kLampStem.y1 });
	l.push_back({ kLampStem.x1, kLampStem.y0, kLampStem.x1, kLampStem.y1 });
	const double top = 0.035, bottom = 0.055;
	l.push_back({ kLampX - top, kShadeTop, kLampX + top, kShadeTop });
	l.push_back({ kLampX - bottom, kShadeBottom, kLampX + bottom, kShadeBottom });
	l.push_back({ kLampX - top, kShadeTop, kLampX - bottom, kShadeBottom });
	l.push_back({ kLampX + top, kShadeTop, kLampX + bottom, kShadeBottom });

	/* Baseboard and floor line across the room, interrupted by the door and the table's shadow. */
	for (double y : { kBaseboardY, kFloorY }) {
		std::vector<RoomLine> pieces;
		add_horizontal_around(y, x_min, x_max, kDoor.x0, kDoor.x1, &pieces);
		for (const RoomLine &p : pieces)
			add_horizontal_around(y, p.x0, p.x1, kUnderTable.x0, kUnderTable.x1, &l);
	}

	/* The sun patch, split by the mullion's shadow: x' = X − (Y − 0.76)·0.9. */
	const double shear = (0.93 - 0.76) * 0.9;
	for (const auto &[a, b] : { std::pair<double, double>{ -0.50, -0.358 }, { -0.342, -0.20 } }) {
		l.push_back({ a, 0.76, b, 0.76 });
		l.push_back({ a + shear, 0.93, b + shear, 0.93 });
		l.push_back({ a, 0.76, a + shear, 0.93 });
		l.push_back({ b, 0.76, b + shear, 0.93 });
	}
	return l;
}

} /* namespace */

SceneLayers ProceduralRoomScene::render(int width, int height) const
{
	CV_Assert(width > 0 && height > 0);
	cv::Mat day(height, width, CV_32FC3), lamp(height, width, CV_32FC3);

	cv::parallel_for_(cv::Range(0, height), [&](const cv::Range &rows) {
		for (int y = rows.start; y < rows.end; y++) {
			float *d = day.ptr<float>(y), *l = lamp.ptr<float>(y);
			const double Y = (y + 0.5) / height;
			for (int x = 0; x < width; x++) {
				const double X = (x + 0.5 - width / 2.0) / height;
				Rgb cd, cl;
				shade_point(X, Y, &cd, &cl);
				d[3 * x] = cd.b, d[3 * x + 1] = cd.g, d[3 * x + 2] = cd.r;
				l[3 * x] = cl.b, l[3 * x + 1] = cl.g, l[3 * x + 2] = cl.r;
			}
		}
	});

	return { { kLayerDaylight, day }, { kLayerLamp, lamp } };
}

} /* namespace autoexposure::sim */

namespace autoexposure::sim {

cv::Mat ProceduralRoomScene::depth(int width, int height) const
{
	CV_Assert(width > 0 && height > 0);
	cv::Mat z(height, width, CV_32FC1);
	cv::parallel_for_(cv::Range(0, height), [&](const cv::Range &rows) {
		for (int y = rows.start; y < rows.end; y++) {
			float *p = z.ptr<float>(y);
			const double Y = (y + 0.5) / height;
			for (int x = 0; x < width; x++)
				p[x] = depth_point((x + 0.5 - width / 2.0) / height, Y);
		}
	});
	return z;
}

LineSegments ProceduralRoomScene::lines(int width, int height) const
{
	/* Pixel centres at integers: X = (x + 0.5 − width/2) / height. */
	const double half = width / 2.0 / height;
	LineSegments out;
	for (const RoomLine &r : room_lines(-half, half)) {
		LineSegment s{ r.x0 * height + width / 2.0 - 0.5, r.y0 * height - 0.5,
			       r.x1 * height + width / 2.0 - 0.5, r.y1 * height - 0.5 };
		LineSegment clipped;
		if (clip_segment(s, -0.5, -0.5, width - 0.5, height - 0.5, &clipped))
			out.push_back(clipped);
	}
	return out;
}

} /* namespace autoexposure::sim */
