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

# CELLGUARD_SANITIZE (CMakeLists.txt). ON, as the option once was, means address. GCC 12's
# -Wmaybe-uninitialized misfires on instrumented code at -O1 (inside std::regex and std::function, for one):
# off in the sanitizer builds only, the default build keeps it.
if(CELLGUARD_SANITIZE AND NOT CELLGUARD_SANITIZE STREQUAL "OFF")
  target_compile_options(cellguard_flags INTERFACE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
endif()
if(CELLGUARD_SANITIZE STREQUAL "address" OR CELLGUARD_SANITIZE STREQUAL "ON")
  set(CELLGUARD_SANITIZE address)
  target_compile_options(cellguard_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                   -fno-sanitize-recover=undefined)
  target_link_options(cellguard_flags INTERFACE -fsanitize=address,undefined)
elseif(CELLGUARD_SANITIZE STREQUAL "thread")
  # GCC's ThreadSanitizer does not model std::atomic_thread_fence and warns where one is used (-Wtsan);
  # every word the hand-offs share is a std::atomic, so the fences hide nothing from it.
  # A target with CELLGUARD_TSAN_UNINSTRUMENTED set (tests/CMakeLists.txt: the per-thread computation) is
  # compiled without instrumentation and still linked with the runtime.
  set(_instrumented "$<NOT:$<BOOL:$<TARGET_PROPERTY:CELLGUARD_TSAN_UNINSTRUMENTED>>>")
  target_compile_options(cellguard_flags INTERFACE $<${_instrumented}:-fsanitize=thread>
                                                   -fno-omit-frame-pointer $<$<CXX_COMPILER_ID:GNU>:-Wno-tsan>)
  target_link_options(cellguard_flags INTERFACE -fsanitize=thread)
elseif(CELLGUARD_SANITIZE AND NOT CELLGUARD_SANITIZE STREQUAL "OFF")
  message(FATAL_ERROR "CELLGUARD_SANITIZE: '${CELLGUARD_SANITIZE}' is none of address, thread or empty")
endif()

# The recorded flags (see BuildInfo.cmake) are the options above plus the build type's flags.

set(CELLGUARD_FP_FLAGS "-ffp-contract=off -fno-fast-math")
