# Warning and floating-point policy for all cellguard targets.
#
# Floating-point flags are pinned so that the same inputs give bit-identical outputs on the same build,
# which is what makes log replay a regression test: no -ffast-math, no contraction of a*b+c into FMA.
add_library(cellguard_flags INTERFACE)
target_compile_options(cellguard_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
  $<$<BOOL:${CELLGUARD_WERROR}>:-Werror>
  -ffp-contract=off -fno-fast-math)
target_compile_definitions(cellguard_flags INTERFACE EIGEN_MPL2_ONLY)

if(CELLGUARD_SANITIZE)
  target_compile_options(cellguard_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                   -fno-sanitize-recover=undefined)
  target_link_options(cellguard_flags INTERFACE -fsanitize=address,undefined)
endif()

# The recorded flags (see BuildInfo.cmake) are the options above plus the build type's flags.

set(CELLGUARD_FP_FLAGS "-ffp-contract=off -fno-fast-math")
