/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * The `parameters` property: a GstStructure string read by
 * ae_structure_to_parameters() (gst/parameter_structure.cpp) into a list,
 * then set on every controller's ParameterTable. Values are set all or
 * nothing: a rejected list changes nothing, an accepted one holds only
 * known names with finite values inside their ranges.
 */
#include <gst/gst.h>

#include <memory>
#include <string>
#include <vector>

#include "autoexposure/controller.h"
#include "fuzz_input.h"
#include "gst_fuzz.h"
#include "parameter_structure.h"

namespace ae = autoexposure;

namespace {

struct Table {
	std::unique_ptr<ae::Controller> controller;
	ae::ParameterList defaults;
	std::string defaults_text;
};

std::vector<Table> &tables()
{
	static std::vector<Table> t;
	return t;
}

} /* namespace */

extern "C" int LLVMFuzzerInitialize(int *argc, char ***argv)
{
	gst_fuzz_init(argc, argv);
	/* Made once: the tables are put back to their defaults after each input. */
	for (int a = 0; a < static_cast<int>(ae::Algorithm::Off); a++) {
		std::string why;
		Table t;
		t.controller = ae::create_controller(static_cast<ae::Algorithm>(a), &why);
		if (!t.controller)
			continue;
		for (const ae::ParameterInfo &p : t.controller->parameters().info())
			t.defaults.emplace_back(p.name, p.default_value);
		t.defaults_text = t.controller->parameters().to_string();
		tables().push_back(std::move(t));
	}
	return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
	const std::string text(reinterpret_cast<const char *>(data), size);
	GstStructure *s = gst_structure_from_string(text.c_str(), nullptr);
	/* The property's structure has a name nobody reads: let the fuzzer skip it. */
	if (s == nullptr)
		s = gst_structure_from_string(("parameters, " + text).c_str(), nullptr);
	if (s == nullptr)
		return 0;

	ae::ParameterList list;
	std::string error;
	const bool ok = ae_structure_to_parameters(s, &list, &error);
	FUZZ_CHECK(ok == error.empty());
	if (ok)
		FUZZ_CHECK(list.size() == static_cast<std::size_t>(gst_structure_n_fields(s)));
	gst_structure_free(s);
	if (!ok)
		return 0;

	for (Table &t : tables()) {
		ae::ParameterTable &table = t.controller->parameters();
		std::string why;
		if (!table.set(list, &why)) {
			FUZZ_CHECK(!why.empty());
			FUZZ_CHECK(table.to_string() == t.defaults_text);
			continue;
		}
		for (const auto &[name, value] : list) {
			bool known = false;
			for (const ae::ParameterInfo &p : table.info()) {
				if (p.name != name)
					continue;
				known = true;
				FUZZ_CHECK(std::isfinite(value) && value >= p.min_value &&
					   value <= p.max_value);
			}
			FUZZ_CHECK(known);
		}
		(void)table.to_string();
		FUZZ_CHECK(table.set(t.defaults, nullptr));
		FUZZ_CHECK(table.to_string() == t.defaults_text);
	}
	return 0;
}
