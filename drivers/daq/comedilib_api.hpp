#pragma once
// The ComediApi seam implemented with comedilib (Debian libcomedi-dev). comedilib.h is included only by the
// implementation file.

#include <memory>

#include "drivers/daq/comedi_api.hpp"

namespace cellguard::daq {

std::unique_ptr<ComediApi> make_comedilib_api();

}  // namespace cellguard::daq
