cmake_minimum_required(VERSION 3.16)
project(voxlum VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(VL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VL_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(VL_CORE_ONLY "Build only the portable core and its numerics tests (cross builds)" OFF)

# -ffp-contract=off: no fused multiply-add, so double-precision setup code gives the
# same bits on x86-64, armhf and aarch64.
add_compile_options(-Wall -Wextra -Werror -ffp-contract=off -D_POSIX_C_SOURCE=200809L)
if(VL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

enable_testing()

# The portable core: no OS headers, no stdio.
file(GLOB VL_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.c)
add_library(voxlum_core STATIC ${VL_CORE_SOURCES})
target_include_directories(voxlum_core PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(voxlum_core PUBLIC m)
# The files that hold the per-sample path are integer-only (integer NEON allowed). For the
# ARM ABIs they are built a second time as objects that tools/check-integer-only.sh
# disassembles before the core is built: any floating-point arithmetic, conversion or
# compare in them fails the build. (The SIMD sample paths, AVX2 on x86-64 and NEON on
# ARM, chosen at run time, run the same integer arithmetic as the scalar loops, and the
# tests require the same bits from both.)
set(VL_SAMPLE_PATH_SOURCES ${CMAKE_SOURCE_DIR}/src/raycast_loops.c ${CMAKE_SOURCE_DIR}/src/fixed.c
                           ${CMAKE_SOURCE_DIR}/src/backend_neon.c)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm)")
  add_library(voxlum_integer_only OBJECT ${VL_SAMPLE_PATH_SOURCES})
  target_include_directories(voxlum_integer_only PRIVATE ${CMAKE_SOURCE_DIR}/src)
  add_custom_target(voxlum_integer_only_check ALL
    COMMAND sh ${CMAKE_SOURCE_DIR}/tools/check-integer-only.sh ${CMAKE_OBJDUMP}
            $<TARGET_OBJECTS:voxlum_integer_only>
    DEPENDS voxlum_integer_only COMMAND_EXPAND_LISTS VERBATIM
    COMMENT "Checking that the sample path has no floating point")
  add_dependencies(voxlum_core voxlum_integer_only_check)
endif()

if(NOT VL_CORE_ONLY)
  find_package(ZLIB REQUIRED)
  find_package(PNG REQUIRED)
  find_package(Threads REQUIRED)

  # File formats shared by the tools and the kiosk.
  file(GLOB VL_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/io/*.c)
  add_library(voxlum_io STATIC ${VL_IO_SOURCES})
  target_include_directories(voxlum_io PUBLIC ${CMAKE_SOURCE_DIR}/io)
  target_link_libraries(voxlum_io PUBLIC voxlum_core ZLIB::ZLIB PNG::PNG)

  # The desktop tool.
  file(GLOB VL_HOST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/*.c)
  add_executable(voxlum ${VL_HOST_SOURCES})
  target_include_directories(voxlum PRIVATE ${CMAKE_SOURCE_DIR}/host)
  target_link_libraries(voxlum PRIVATE voxlum_io Threads::Threads)
endif()

# Further parts (tests, firmware, fuzzers) each add a fragment here.
file(GLOB VL_PARTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cmake/parts/*.cmake)
list(SORT VL_PARTS)
foreach(part ${VL_PARTS})
  include(${part})
endforeach()
