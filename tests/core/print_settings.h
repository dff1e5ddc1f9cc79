/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <ostream>

#include "autoexposure/exposure_settings.h"

namespace autoexposure {

/* Readable gtest failure messages for settings. */
inline void PrintTo(const ExposureSettings &s, std::ostream *os)
{
	*os << "{" << s.exposure_us << " us, " << s.gain_db << " dB, focus " << s.focus << "}";
}

} /* namespace autoexposure */
