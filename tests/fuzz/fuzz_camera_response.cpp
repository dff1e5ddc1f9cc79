/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * The camera-response file parser (CameraResponse::parse, what open() and
 * load() read a file with). The input is the file. An accepted curve must
 * keep the class' promises — g′ finite and > 0 for every finite code, g
 * finite over the valid range, NaN in gives NaN out — and read back equal
 * after write().
 */
#include <sstream>
#include <string>
#include <vector>

#include "autoexposure/camera_response.h"
#include "fuzz_input.h"

namespace ae = autoexposure;

namespace {

void check_curve(const ae::CameraResponse &r, const std::vector<double> &extra_codes)
{
	std::vector<double> codes = { 0.0, 1.0, -1.0, 2.0, 0.5, r.valid_min(), r.valid_max(),
				      1e300, -1e300, std::numeric_limits<double>::denorm_min() };
	codes.insert(codes.end(), extra_codes.begin(), extra_codes.end());
	for (int j = 0; j + 1 < r.size(); j += std::max(1, r.size() / 64))
		codes.push_back(0.5 * (r.codes()[j] + r.codes()[j + 1]));
	for (double c : codes) {
		if (!std::isfinite(c))
			continue;
		const double d = r.g_prime(c);
		FUZZ_CHECK(std::isfinite(d) && d > 0.0);
		if (c >= r.valid_min() && c <= r.valid_max())
			FUZZ_CHECK(std::isfinite(r.g(c)));
	}
	FUZZ_CHECK(std::isnan(r.g(std::nan(""))) && std::isnan(r.g_prime(std::nan(""))));
	for (float v : r.g_prime_table(256))
		FUZZ_CHECK(std::isfinite(v) && v >= 0.0f);
}

} /* namespace */

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
	std::istringstream in(std::string(reinterpret_cast<const char *>(data), size));
	ae::CameraResponse r;
	std::string error;
	if (!ae::CameraResponse::parse(in, "fuzz", &r, &error)) {
		FUZZ_CHECK(!error.empty());
		return 0;
	}
	/* Codes to probe: the first bytes once more, read as numbers. */
	FuzzInput probe(data, size);
	std::vector<double> extra;
	for (int i = 0; i < 8; i++)
		extra.push_back(probe.number());
	check_curve(r, extra);

	std::ostringstream out;
	r.write(out, "fuzz");
	std::istringstream again(out.str());
	ae::CameraResponse back;
	FUZZ_CHECK(ae::CameraResponse::parse(again, "written", &back, &error));
	FUZZ_CHECK(back.codes() == r.codes() && back.log_exposures() == r.log_exposures());
	return 0;
}
