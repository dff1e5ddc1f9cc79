/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * Replays a saved corpus through a fuzz target without libFuzzer, so a
 * gcc build (CI) runs every corpus file and regression input once:
 *   fuzz_<name>-replay FILE|DIRECTORY…
 * Exits non-zero on an unreadable path or an empty corpus; a crash or a
 * failed FUZZ_CHECK aborts with the file named on stderr before it.
 */
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size);
/* Optional in a target, as in libFuzzer. */
extern "C" int LLVMFuzzerInitialize(int *argc, char ***argv) __attribute__((weak));

int main(int argc, char **argv)
{
	namespace fs = std::filesystem;
	if (LLVMFuzzerInitialize)
		LLVMFuzzerInitialize(&argc, &argv);

	std::vector<fs::path> files;
	for (int i = 1; i < argc; i++) {
		std::error_code ec;
		const fs::path p(argv[i]);
		if (fs::is_directory(p, ec)) {
			for (const auto &e : fs::directory_iterator(p, ec))
				if (e.is_regular_file())
					files.push_back(e.path());
		} else if (fs::is_regular_file(p, ec)) {
			files.push_back(p);
		} else {
			std::fprintf(stderr, "%s: no such file or directory\n", argv[i]);
			return 2;
		}
	}
	/* Sorted: a failure names the same file on every run. */
	std::sort(files.begin(), files.end());
	if (files.empty()) {
		std::fprintf(stderr, "no corpus files given\n");
		return 2;
	}

	for (const fs::path &f : files) {
		std::ifstream in(f, std::ios::binary);
		if (!in) {
			std::fprintf(stderr, "%s: cannot read\n", f.c_str());
			return 2;
		}
		const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
					      std::istreambuf_iterator<char>());
		std::fprintf(stderr, "%s\n", f.c_str());
		LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t *>(bytes.data()),
				       bytes.size());
	}
	std::printf("%zu inputs replayed\n", files.size());
	return 0;
}
