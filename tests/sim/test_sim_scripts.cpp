/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Illumination, motion, object and target scripts: syntax, errors and values. */
#include <cmath>
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "autoexposure/sim/box_script.h"
#include "autoexposure/sim/illumination_script.h"
#include "autoexposure/sim/motion_path.h"
#include "autoexposure/sim/spec_parser.h"
#include "autoexposure/sim/target_script.h"
#include "comma_locale.h"

using namespace autoexposure::sim;

namespace {

IlluminationScript parse_ok(const std::string &text)
{
	IlluminationScript s;
	std::string error;
	EXPECT_TRUE(IlluminationScript::parse(text, &s, &error)) << text << ": " << error;
	return s;
}

double day(const IlluminationScript &s, std::uint64_t frame)
{
	return s.factor(kLayerDaylight, frame, 0.0, 0.01);
}

double lamp(const IlluminationScript &s, std::uint64_t frame)
{
	return s.factor(kLayerLamp, frame, 0.0, 0.01);
}

} /* namespace */

TEST(SpecParser, SplitsTermsAndFields)
{
	std::vector<SpecTerm> terms;
	std::string error;
	ASSERT_TRUE(parse_spec_list(" ramp, to = 0.5 ,frames=(int)10 ; step,frame=3,factor=(double)2;", &terms, &error)) << error;
	ASSERT_EQ(terms.size(), 2u);
	EXPECT_EQ(terms[0].name, "ramp");
	ASSERT_EQ(terms[0].fields.size(), 2u);
	EXPECT_EQ(terms[0].fields[0].first, "to");
	EXPECT_EQ(terms[0].fields[0].second, "0.5");
	EXPECT_EQ(terms[0].fields[1].second, "10");
	EXPECT_EQ(terms[1].fields[1].second, "2");

	for (const char *bad : { "ramp,to", "ramp,=3", ",x=1", "a,b=1,b=2", "a b" }) {
		EXPECT_FALSE(parse_spec_list(bad, &terms, &error)) << bad;
		EXPECT_FALSE(error.empty());
	}
}

/* An application that called setlocale(LC_ALL, "") under de_DE: "8.5" is
 * still eight and a half, as GStreamer's own g_ascii_strtod reads it. */
TEST(SpecParser, NumbersIgnoreTheProcessLocale)
{
	std::string error;
	const IlluminationScript sunset = parse_ok("sunset,frames=300,stops=8.5");
	MotionPath pan;
	TargetScript tag;
	BoxScript box;
	ASSERT_TRUE(MotionPath::parse("pan,speed=2.5", &pan, &error)) << error;
	ASSERT_TRUE(TargetScript::parse("tag,size=0.25,x=0.4", &tag, &error)) << error;
	ASSERT_TRUE(BoxScript::parse("box,x=0.4", &box, &error)) << error;

	locale_test::CommaLocale comma;
	if (!comma.active())
		GTEST_SKIP() << comma.why_not();
	ASSERT_EQ(std::strtod("8.5", nullptr), 8.0) << "the comma locale is not in force";

	const IlluminationScript sunset_comma = parse_ok("sunset,frames=300,stops=8.5");
	for (std::uint64_t f : { 0, 100, 299, 300 })
		EXPECT_EQ(day(sunset_comma, f), day(sunset, f)) << "frame " << f;
	MotionPath pan_comma;
	TargetScript tag_comma;
	BoxScript box_comma;
	EXPECT_TRUE(MotionPath::parse("pan,speed=2.5", &pan_comma, &error)) << error;
	EXPECT_EQ(pan_comma, pan);
	EXPECT_TRUE(TargetScript::parse("tag,size=0.25,x=0.4", &tag_comma, &error)) << error;
	EXPECT_EQ(tag_comma, tag);
	EXPECT_TRUE(BoxScript::parse("box,x=0.4", &box_comma, &error)) << error;
	EXPECT_EQ(box_comma, box);
}

TEST(IlluminationScript, ConstantIsIdentity)
{
	IlluminationScript s = parse_ok("constant");
	EXPECT_TRUE(s.is_constant());
	EXPECT_DOUBLE_EQ(day(s, 0), 1.0);
	EXPECT_DOUBLE_EQ(lamp(s, 1000), 1.0);
	EXPECT_DOUBLE_EQ(day(parse_ok("constant,factor=0.25"), 5), 0.25);
}

TEST(IlluminationScript, Ramp)
{
	IlluminationScript s = parse_ok("ramp,from=1,to=0.5,start=10,frames=20");
	EXPECT_DOUBLE_EQ(day(s, 0), 1.0);
	EXPECT_DOUBLE_EQ(day(s, 10), 1.0);
	EXPECT_DOUBLE_EQ(day(s, 20), 0.75);
	EXPECT_DOUBLE_EQ(day(s, 30), 0.5);
	EXPECT_DOUBLE_EQ(day(s, 1000), 0.5);
	EXPECT_DOUBLE_EQ(lamp(s, 20), 0.75) << "layer defaults to all";
}

TEST(IlluminationScript, StepSwitchesALayer)
{
	IlluminationScript s = parse_ok("step,layer=lamp,frame=150,factor=0");
	EXPECT_DOUBLE_EQ(lamp(s, 149), 1.0);
	EXPECT_DOUBLE_EQ(lamp(s, 150), 0.0);
	EXPECT_DOUBLE_EQ(day(s, 150), 1.0);

	IlluminationScript on = parse_ok("step,layer=lamp,before=0,frame=5,factor=1");
	EXPECT_DOUBLE_EQ(lamp(on, 4), 0.0);
	EXPECT_DOUBLE_EQ(lamp(on, 5), 1.0);
}

TEST(IlluminationScript, SunsetPlusLampStep)
{
	IlluminationScript s = parse_ok("sunset,frames=300,stops=8;step,layer=lamp,frame=150,factor=0");
	EXPECT_DOUBLE_EQ(day(s, 0), 1.0);
	/* Smoothstep in stops: half way is half the stops. */
	EXPECT_NEAR(day(s, 150), std::exp2(-4.0), 1e-12);
	EXPECT_NEAR(day(s, 300), std::exp2(-8.0), 1e-12);
	EXPECT_NEAR(day(s, 900), std::exp2(-8.0), 1e-12);
	/* Smooth: the fall starts and ends slowly. */
	EXPECT_GT(day(s, 1), 0.999);
	EXPECT_NEAR(std::log2(day(s, 299)), -8.0, 0.001);
	/* sunset addresses daylight only; the lamp follows its own step. */
	EXPECT_DOUBLE_EQ(lamp(s, 100), 1.0);
	EXPECT_DOUBLE_EQ(lamp(s, 200), 0.0);
}

TEST(IlluminationScript, SunriseIsSunsetReversed)
{
	IlluminationScript rise = parse_ok("sunrise,frames=200,stops=6,start=50");
	IlluminationScript set = parse_ok("sunset,frames=200,stops=6,start=50");
	EXPECT_NEAR(day(rise, 0), std::exp2(-6.0), 1e-12);
	EXPECT_NEAR(day(rise, 150), std::exp2(-3.0), 1e-12);
	EXPECT_DOUBLE_EQ(day(rise, 250), 1.0);
	for (int n = 0; n <= 300; n += 25)
		EXPECT_NEAR(day(rise, n) * day(set, n), std::exp2(-6.0), 1e-12) << n;
	/* The target's light can follow too. */
	IlluminationScript target = parse_ok("sunrise,layer=target,frames=10,stops=2");
	EXPECT_NEAR(target.factor(kLayerTarget, 0, 0.0, 0.01), 0.25, 1e-12);
	EXPECT_DOUBLE_EQ(day(target, 0), 1.0);
}

TEST(IlluminationScript, FlickerIntegratesOverTheShutter)
{
	IlluminationScript s = parse_ok("flicker,hz=100,depth=0.5");
	/* A shutter of whole periods sees the mean. */
	EXPECT_NEAR(s.factor(kLayerDaylight, 0, 0.0123, 0.010), 1.0, 1e-9);
	EXPECT_NEAR(s.factor(kLayerDaylight, 0, 0.0, 0.020), 1.0, 1e-9);
	/* A very short shutter sees the instantaneous value: the peak at 2.5 ms. */
	EXPECT_NEAR(s.factor(kLayerDaylight, 0, 0.0025, 1e-9), 1.5, 1e-6);
	EXPECT_NEAR(s.factor(kLayerDaylight, 0, 0.0075, 1e-9), 0.5, 1e-6);
	/* Half a period from the zero crossing: mean of sin over [0, π] = 2/π. */
	EXPECT_NEAR(s.factor(kLayerDaylight, 0, 0.0, 0.005), 1.0 + 0.5 * 2.0 / M_PI, 1e-9);
	/* The phase shifts the wave: +90° puts the peak at t = 0. */
	IlluminationScript p = parse_ok("flicker,hz=100,depth=1,phase=90");
	EXPECT_NEAR(p.factor(kLayerLamp, 0, 0.0, 1e-9), 2.0, 1e-6);
}

TEST(IlluminationScript, RejectsBadScriptsAndKeepsTheOldOne)
{
	IlluminationScript s = parse_ok("constant,factor=0.5");
	for (const char *bad : {
		     "", ";", "bogus", "ramp,to=1", "ramp,frames=0,to=1", "ramp,frames=10",
		     "step,frame=3,factor=-1", "step,factor=2", "sunset,frames=10,colour=red",
		     "constant,factor=abc", "constant,factor=1e999", "flicker,hz=100,depth=2",
		     "flicker,depth=0.5", "step,layer=moon,frame=1,factor=0",
		     "constant;step,frame", "ramp,to=1,frames=10,to=2", "constant,factor=nan" }) {
		std::string error;
		EXPECT_FALSE(IlluminationScript::parse(bad, &s, &error)) << "\"" << bad << "\"";
		EXPECT_FALSE(error.empty()) << "\"" << bad << "\"";
	}
	EXPECT_DOUBLE_EQ(day(s, 0), 0.5);
}

TEST(IlluminationScript, ErrorsSayWhatIsWrong)
{
	IlluminationScript s;
	std::string error;
	EXPECT_FALSE(IlluminationScript::parse("ramp,to=1,frame=10", &s, &error));
	EXPECT_NE(error.find("frames"), std::string::npos) << error;
	EXPECT_FALSE(IlluminationScript::parse("ramp,to=1,frames=10,frame=3", &s, &error));
	EXPECT_NE(error.find("unknown field \"frame\""), std::string::npos) << error;
	EXPECT_FALSE(IlluminationScript::parse("moonrise,frames=3", &s, &error));
	EXPECT_NE(error.find("moonrise"), std::string::npos) << error;
}

TEST(MotionPath, ParsesNoneAndPan)
{
	MotionPath m;
	std::string error;
	ASSERT_TRUE(MotionPath::parse("none", &m, &error)) << error;
	EXPECT_DOUBLE_EQ(m.overscan(), 1.0);
	EXPECT_EQ(m.crop_x(100, 50), 0);

	ASSERT_TRUE(MotionPath::parse("pan,speed=30", &m, &error)) << error;
	EXPECT_DOUBLE_EQ(m.overscan(), 1.5);
	ASSERT_TRUE(MotionPath::parse("pan,speed=3,width=2", &m, &error)) << error;
	EXPECT_DOUBLE_EQ(m.overscan(), 2.0);

	MotionPath keep = m;
	for (const char *bad : { "", "zoom", "pan,speed=-1", "pan,velocity=2", "none;pan",
				 "pan,width=0.5", "none,speed=3" }) {
		EXPECT_FALSE(MotionPath::parse(bad, &m, &error)) << bad;
		EXPECT_FALSE(error.empty());
	}
	EXPECT_EQ(m, keep);
}

TEST(MotionPath, PanBouncesBetweenTheEdges)
{
	MotionPath m;
	std::string error;
	ASSERT_TRUE(MotionPath::parse("pan,speed=30", &m, &error));
	const int expected[] = { 0, 30, 60, 90, 80, 50, 20, 10, 40, 70, 100, 70 };
	for (int f = 0; f < 12; f++)
		EXPECT_EQ(m.crop_x(f, 100), expected[f]) << "frame " << f;
	EXPECT_EQ(m.crop_x(5, 0), 0) << "no room to move";
}

/* The words hdrsimsrc's motion, object and target properties refuse a script
 * with: one pair of input and message per kind of mistake, including which
 * mistake wins when a script has two. */
TEST(OneTermScripts, ErrorsAreWordForWord)
{
	const struct {
		const char *kind;
		const char *text;
		const char *error;
	} cases[] = {
		{ "motion", "zoom", "unknown motion \"zoom\" (none, pan)" },
		{ "motion", "none;pan", "motion takes exactly one term: none or pan,speed=…" },
		{ "motion", "none,speed=3", "none: unknown field \"speed\"" },
		{ "motion", "pan,velocity=2", "pan: unknown field \"velocity\"" },
		{ "motion", "pan,every=2.5", "pan every= must be a whole number of frames" },
		{ "motion", "pan,deg=5", "pan deg= needs every= and replaces speed=" },
		{ "object", "", "object takes exactly one term: none or box,…" },
		{ "object", "ball", "unknown object \"ball\" (none, box)" },
		{ "object", "box,x=2,colour=red", "box: x=2 is outside [0, 1]" },
		{ "object", "box,colour=red", "box: unknown field \"colour\"" },
		{ "object", "box,white=0.1,black=0.2,colour=red",
		  "box white reflectance must exceed black" },
		{ "target", "tag;tag", "target takes exactly one term: none or tag,…" },
		{ "target", "qr", "unknown target \"qr\" (none, tag)" },
		{ "target", "tag,family=qr",
		  "tag: family=qr is not one of tag36h11|tag25h9|tag16h5|tagStandard41h12" },
		{ "target", "tag,id=1.5,colour=red", "target id must be a whole number" },
		{ "target", "tag,white=0.1,black=0.2", "target white reflectance must exceed black" },
		{ "target", "none,id=3", "none: unknown field \"id\"" },
	};
	for (const auto &c : cases) {
		std::string error;
		bool ok = true;
		if (std::string(c.kind) == "motion") {
			MotionPath m;
			ok = MotionPath::parse(c.text, &m, &error);
		} else if (std::string(c.kind) == "object") {
			BoxScript b;
			ok = BoxScript::parse(c.text, &b, &error);
		} else {
			TargetScript t;
			ok = TargetScript::parse(c.text, &t, &error);
		}
		EXPECT_FALSE(ok) << c.kind << " \"" << c.text << "\"";
		EXPECT_EQ(error, c.error) << c.kind << " \"" << c.text << "\"";
	}
}
