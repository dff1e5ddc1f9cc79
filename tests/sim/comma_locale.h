/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

/*
 * A comma-decimal locale for the scope of a test, as an application that
 * called setlocale(LC_ALL, "") under de_DE has: an installed one when there
 * is, else one compiled with localedef into a temporary folder found through
 * LOCPATH (Debian's `locales` package holds the sources). When neither
 * works, active() is false and why_not() says why, for GTEST_SKIP.
 */

#include <clocale>
#include <cstdlib>
#include <string>

#include <ftw.h>
#include <unistd.h>

#include <gtest/gtest.h>

namespace locale_test {

class CommaLocale
{
public:
	CommaLocale()
	{
		const char *old = std::setlocale(LC_ALL, nullptr);
		saved_ = old ? old : "C";
		for (const char *name : { "de_DE.UTF-8", "de_DE.utf8", "fr_FR.UTF-8" }) {
			if (use(name))
				return;
		}
		const std::string &dir = compiled_dir();
		if (dir.empty()) {
			why_not_ = "no comma-decimal locale is installed and localedef could not "
				   "make de_DE.UTF-8 (is Debian's `locales` package installed?)";
			return;
		}
		const char *locpath = std::getenv("LOCPATH");
		had_locpath_ = locpath != nullptr;
		if (locpath)
			old_locpath_ = locpath;
		setenv("LOCPATH", dir.c_str(), 1);
		set_locpath_ = true;
		if (!use("de_DE.UTF-8"))
			why_not_ = "de_DE.UTF-8 compiled into " + dir + " does not load";
	}
	~CommaLocale()
	{
		std::setlocale(LC_ALL, saved_.c_str());
		if (set_locpath_) {
			if (had_locpath_)
				setenv("LOCPATH", old_locpath_.c_str(), 1);
			else
				unsetenv("LOCPATH");
		}
	}
	CommaLocale(const CommaLocale &) = delete;
	CommaLocale &operator=(const CommaLocale &) = delete;

	bool active() const { return active_; }
	const std::string &why_not() const { return why_not_; }

private:
	bool use(const char *name)
	{
		if (!std::setlocale(LC_ALL, name))
			return false;
		const std::lconv *lc = std::localeconv();
		if (lc && lc->decimal_point && std::string(lc->decimal_point) == ",") {
			active_ = true;
			return true;
		}
		std::setlocale(LC_ALL, saved_.c_str());
		return false;
	}

	/* Compiled once per process, removed at exit; empty when localedef fails. */
	static const std::string &compiled_dir()
	{
		static const struct Compiled {
			std::string dir;
			Compiled()
			{
				std::string tmpl = ::testing::TempDir() + "ae-locale-XXXXXX";
				if (!::mkdtemp(tmpl.data()))
					return;
				const std::string cmd = "localedef -c -i de_DE -f UTF-8 '" + tmpl +
							"/de_DE.UTF-8' >/dev/null 2>&1";
				/* -c: warnings about the locale sources do not make it fail. */
				(void)std::system(cmd.c_str());
				if (::access((tmpl + "/de_DE.UTF-8").c_str(), F_OK) == 0)
					dir = tmpl;
				else
					::rmdir(tmpl.c_str());
			}
			~Compiled()
			{
				if (!dir.empty())
					::nftw(dir.c_str(), remove_entry, 8, FTW_DEPTH | FTW_PHYS);
			}
			static int remove_entry(const char *path, const struct stat *, int, struct FTW *)
			{
				return ::remove(path);
			}
		} compiled;
		return compiled.dir;
	}

	std::string saved_;
	std::string old_locpath_;
	bool had_locpath_ = false;
	bool set_locpath_ = false;
	bool active_ = false;
	std::string why_not_;
};

} /* namespace locale_test */
