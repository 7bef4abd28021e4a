#pragma once

// LabComm2014 codec: everything a user of the library needs. See docs/labcomm.md.

#include "drivers/labcomm/decoder.hpp"        // IWYU pragma: export
#include "drivers/labcomm/encoder.hpp"        // IWYU pragma: export
#include "drivers/labcomm/error.hpp"          // IWYU pragma: export
#include "drivers/labcomm/packet.hpp"         // IWYU pragma: export
#include "drivers/labcomm/signature.hpp"      // IWYU pragma: export
#include "drivers/labcomm/stream_reader.hpp"  // IWYU pragma: export
#include "drivers/labcomm/types.hpp"          // IWYU pragma: export
#include "drivers/labcomm/value_codec.hpp"    // IWYU pragma: export
