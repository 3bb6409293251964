# The NEON sample path (src/backend_neon.c) on the ARM ABIs: built for NEON even where the
# build's baseline lacks it (then chosen at run time from the CPU's features), compared
# with the scalar path under qemu-user, and the integer-only check shown to catch floats.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^arm")
  include(CheckCSourceCompiles)
  check_c_source_compiles("#ifndef __ARM_NEON
#error no NEON
#endif
int main(void) { return 0; }" VL_NEON_BASELINE)
  if(NOT VL_NEON_BASELINE)
    # Cortex-A7 and A8 both have VFPv3 with NEON
    set_source_files_properties(${CMAKE_SOURCE_DIR}/src/backend_neon.c PROPERTIES
      COMPILE_OPTIONS "-mfpu=neon" COMPILE_DEFINITIONS VL_NEON_RUNTIME=1)
  endif()
endif()

if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm)")
  add_executable(test_core_neon ${CMAKE_SOURCE_DIR}/tests/core/test_neon.c)
  target_include_directories(test_core_neon PRIVATE ${CMAKE_SOURCE_DIR}/tests/core)
  target_link_libraries(test_core_neon PRIVATE voxlum_core)
  add_test(NAME core_neon COMMAND test_core_neon)
  set_tests_properties(core_neon PROPERTIES LABELS neon)

  # A small object with a float multiply and a conversion next to integer code: the check
  # must reject it, naming both float functions and not the integer one.
  add_library(vl_planted_float OBJECT ${CMAKE_SOURCE_DIR}/tests/core/test_neon_planted.c)
  add_test(NAME integer_only_planted_float
    COMMAND sh -c "out=$(sh \"$0\" \"$1\" \"$2\"); rc=$?; printf '%s\\n' \"$out\"; \
[ $rc -eq 1 ] && printf '%s' \"$out\" | grep -q ' in vl_planted_scale:' && \
printf '%s' \"$out\" | grep -q ' in vl_planted_convert:' && \
! printf '%s' \"$out\" | grep -q ' in vl_planted_int:'"
            ${CMAKE_SOURCE_DIR}/tools/check-integer-only.sh ${CMAKE_OBJDUMP}
            $<TARGET_OBJECTS:vl_planted_float>)
  set_tests_properties(integer_only_planted_float PROPERTIES LABELS neon)
endif()
