/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * ParameterTable: defaults, all-or-nothing updates, readable errors.
 */
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "autoexposure/parameters.h"

using namespace autoexposure;

namespace {

/* Two tunables: alpha in 0 … 1 (default 0.5), beta in 1 … 10 (default 2). */
struct Tunables {
	double alpha = -1.0;
	double beta = -1.0;
	ParameterTable table;

	Tunables()
	{
		table.add({"alpha", 0.0, 1.0, 0.5, "share of something"}, &alpha);
		table.add({"beta", 1.0, 10.0, 2.0, "ratio of something"}, &beta);
	}
};

/* A number and two switches, one on and one off by default. */
struct Switches {
	double alpha = -1.0;
	bool refine = false;
	bool predict = true;
	ParameterTable table;

	Switches()
	{
		table.add({"alpha", 0.0, 1.0, 0.5, "share of something"}, &alpha);
		table.add_switch("refine", true, "on: refine the estimate", &refine);
		table.add_switch("predict", false, "on: stop at the predicted peak", &predict);
	}
};

} /* namespace */

TEST(ParameterTable, AddSetsTheDefault)
{
	Tunables t;
	EXPECT_EQ(t.alpha, 0.5);
	EXPECT_EQ(t.beta, 2.0);
	ASSERT_EQ(t.table.info().size(), 2u);
	EXPECT_EQ(t.table.info()[0].name, "alpha");
	EXPECT_EQ(t.table.info()[1].name, "beta");
	EXPECT_EQ(t.table.info()[1].min_value, 1.0);
	EXPECT_EQ(t.table.info()[1].max_value, 10.0);
	EXPECT_EQ(t.table.info()[1].description, "ratio of something");
}

TEST(ParameterTable, SetValidValues)
{
	Tunables t;
	std::string error;
	ASSERT_TRUE(t.table.set({{"alpha", 0.7}, {"beta", 3.0}}, &error)) << error;
	EXPECT_EQ(t.alpha, 0.7);
	EXPECT_EQ(t.beta, 3.0);

	/* Only the named ones change. */
	ASSERT_TRUE(t.table.set({{"beta", 4.0}}, &error)) << error;
	EXPECT_EQ(t.alpha, 0.7);
	EXPECT_EQ(t.beta, 4.0);

	/* The range is inclusive. */
	ASSERT_TRUE(t.table.set({{"alpha", 0.0}, {"beta", 10.0}}, &error)) << error;
	EXPECT_EQ(t.alpha, 0.0);
	EXPECT_EQ(t.beta, 10.0);
	ASSERT_TRUE(t.table.set({{"alpha", 1.0}, {"beta", 1.0}}, &error)) << error;
	EXPECT_EQ(t.alpha, 1.0);
	EXPECT_EQ(t.beta, 1.0);

	/* An empty list is a valid no-op. */
	EXPECT_TRUE(t.table.set({}, &error));
	EXPECT_EQ(t.alpha, 1.0);
}

TEST(ParameterTable, UnknownNameRejectsAll)
{
	Tunables t;
	ASSERT_TRUE(t.table.set({{"alpha", 0.7}, {"beta", 3.0}}, nullptr));

	/* A valid value before the unknown name must not be applied. */
	std::string error;
	EXPECT_FALSE(t.table.set({{"alpha", 0.9}, {"beta", 5.0}, {"gamma", 1.0}}, &error));
	EXPECT_EQ(t.alpha, 0.7);
	EXPECT_EQ(t.beta, 3.0);
	/* The message names the unknown field and lists the known ones. */
	EXPECT_NE(error.find("\"gamma\""), std::string::npos) << error;
	EXPECT_NE(error.find("alpha"), std::string::npos) << error;
	EXPECT_NE(error.find("beta"), std::string::npos) << error;

	/* Unknown first, valid after it. */
	error.clear();
	EXPECT_FALSE(t.table.set({{"Alpha", 0.1}, {"beta", 6.0}}, &error));
	EXPECT_EQ(t.alpha, 0.7);
	EXPECT_EQ(t.beta, 3.0);
	EXPECT_NE(error.find("\"Alpha\""), std::string::npos) << error;

	/* No error string wanted: still rejected. */
	EXPECT_FALSE(t.table.set({{"alpha", 0.2}, {"delta", 1.0}}, nullptr));
	EXPECT_EQ(t.alpha, 0.7);
}

TEST(ParameterTable, OutOfRangeRejectsAll)
{
	Tunables t;
	std::string error;
	EXPECT_FALSE(t.table.set({{"alpha", 0.2}, {"beta", 11.0}}, &error));
	EXPECT_EQ(t.alpha, 0.5);
	EXPECT_EQ(t.beta, 2.0);
	EXPECT_NE(error.find("beta"), std::string::npos) << error;
	EXPECT_NE(error.find("11"), std::string::npos) << error;

	error.clear();
	EXPECT_FALSE(t.table.set({{"alpha", -0.01}, {"beta", 5.0}}, &error));
	EXPECT_EQ(t.alpha, 0.5);
	EXPECT_EQ(t.beta, 2.0);
	EXPECT_NE(error.find("alpha"), std::string::npos) << error;

	EXPECT_FALSE(t.table.set({{"beta", 0.999}}, &error));
	EXPECT_EQ(t.beta, 2.0);
}

TEST(ParameterTable, NonFiniteRejectsAll)
{
	Tunables t;
	const double nan = std::numeric_limits<double>::quiet_NaN();
	const double inf = std::numeric_limits<double>::infinity();
	std::string error;
	/* NaN compares false with both bounds; it must still be caught. */
	EXPECT_FALSE(t.table.set({{"alpha", 0.3}, {"beta", nan}}, &error));
	EXPECT_EQ(t.alpha, 0.5);
	EXPECT_EQ(t.beta, 2.0);
	EXPECT_NE(error.find("beta"), std::string::npos) << error;
	EXPECT_FALSE(t.table.set({{"alpha", nan}}, &error));
	EXPECT_EQ(t.alpha, 0.5);
	EXPECT_FALSE(t.table.set({{"beta", inf}}, &error));
	EXPECT_FALSE(t.table.set({{"alpha", -inf}}, &error));
	EXPECT_EQ(t.alpha, 0.5);
	EXPECT_EQ(t.beta, 2.0);
}

TEST(ParameterTable, ToString)
{
	Tunables t;
	EXPECT_EQ(t.table.to_string(), "alpha=0.5,beta=2");
	ASSERT_TRUE(t.table.set({{"alpha", 0.25}, {"beta", 7.5}}, nullptr));
	EXPECT_EQ(t.table.to_string(), "alpha=0.25,beta=7.5");

	const ParameterTable empty;
	EXPECT_EQ(empty.to_string(), "");
}

TEST(ParameterTable, EmptyTableRejectsAnyName)
{
	ParameterTable empty;
	std::string error;
	EXPECT_FALSE(empty.set({{"alpha", 0.5}}, &error));
	EXPECT_NE(error.find("\"alpha\""), std::string::npos) << error;
	EXPECT_NE(error.find("(none)"), std::string::npos) << error;
}

TEST(ParameterTable, SwitchDefaultsAndKind)
{
	Switches t;
	EXPECT_TRUE(t.refine);
	EXPECT_FALSE(t.predict);
	ASSERT_EQ(t.table.info().size(), 3u);
	EXPECT_EQ(t.table.info()[0].kind, ParameterKind::Number);
	EXPECT_EQ(t.table.info()[1].kind, ParameterKind::Boolean);
	EXPECT_EQ(t.table.info()[1].default_value, 1.0);
	EXPECT_EQ(t.table.info()[2].default_value, 0.0);
	EXPECT_EQ(t.table.info()[2].min_value, 0.0);
	EXPECT_EQ(t.table.info()[2].max_value, 1.0);
	EXPECT_EQ(t.table.to_string(), "alpha=0.5,refine=true,predict=false");
}

TEST(ParameterTable, SwitchesTakeZeroAndOne)
{
	Switches t;
	std::string error;
	/* =0 and =1, as pipelines wrote them when switches were numbers. */
	ASSERT_TRUE(t.table.set({{"refine", 0.0}, {"predict", 1.0}}, &error)) << error;
	EXPECT_FALSE(t.refine);
	EXPECT_TRUE(t.predict);
	EXPECT_EQ(t.table.to_string(), "alpha=0.5,refine=false,predict=true");
	ASSERT_TRUE(t.table.set({{"refine", 1.0}}, &error)) << error;
	EXPECT_TRUE(t.refine);
	EXPECT_TRUE(t.predict);
}

TEST(ParameterTable, MalformedSwitchRejectsAll)
{
	Switches t;
	const double nan = std::numeric_limits<double>::quiet_NaN();
	for (double bad : {0.5, 0.3, 2.0, -1.0, nan}) {
		std::string error;
		EXPECT_FALSE(t.table.set({{"alpha", 0.2}, {"predict", 1.0}, {"refine", bad}}, &error))
			<< bad;
		EXPECT_NE(error.find("\"refine\""), std::string::npos) << error;
		EXPECT_NE(error.find("not a boolean"), std::string::npos) << error;
		EXPECT_NE(error.find("true/false"), std::string::npos) << error;
		/* Nothing changed, the valid entries before it neither. */
		EXPECT_EQ(t.alpha, 0.5);
		EXPECT_TRUE(t.refine);
		EXPECT_FALSE(t.predict);
	}
	/* A number still takes any value in its range. */
	ASSERT_TRUE(t.table.set({{"alpha", 0.3}}, nullptr));
	EXPECT_EQ(t.alpha, 0.3);
}
