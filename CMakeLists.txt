cmake_minimum_required(VERSION 3.20)
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/VERSION GF_VERSION LIMIT_COUNT 1)
project(gf VERSION ${GF_VERSION} LANGUAGES C CXX
        DESCRIPTION "Geometry fields: triangle meshes to ray-lookup tables for real-time reflections")

include(GNUInstallDirs)

# The public header carries the version too (for users' #if); keep them equal.
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/libgf/include/gf/status.h _gf_hdr_version
     REGEX "#define GF_VERSION_STRING")
if(NOT _gf_hdr_version MATCHES "\"${GF_VERSION}\"")
  message(FATAL_ERROR "VERSION (${GF_VERSION}) and GF_VERSION_STRING in gf/status.h differ")
endif()
include(CMakePackageConfigHelpers)

option(GF_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GF_BUILD_TESTS "Build the test suite" ON)
option(GF_BUILD_BENCH "Build the benchmarks in bench/" OFF)
option(GF_WERROR "Treat warnings as errors" OFF)
option(GF_FUZZ "Build the libFuzzer targets (clang; make fuzz)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_C_VISIBILITY_PRESET hidden)
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# Installed commands find the installed libgf wherever the prefix is.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

add_compile_definitions(_POSIX_C_SOURCE=200809L)
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  add_compile_options(-Wall -Wextra -Wno-unused-parameter)
  if(GF_WERROR)
    add_compile_options(-Werror)
  endif()
endif()

if(GF_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GF_FUZZ needs clang: configure with CC=clang CXX=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

if(GF_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Dependencies: all from Debian's packages (scripts/install-deps.sh).
find_package(Threads REQUIRED)
find_package(Eigen3 3.1 REQUIRED)
find_package(CGAL REQUIRED)
include(CGAL_Eigen3_support)
find_package(OpenMesh REQUIRED CONFIG)
find_package(OpenEXR 3 REQUIRED CONFIG)
find_package(draco REQUIRED CONFIG)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
find_package(PNG REQUIRED)

# One list of commands drives the build, the man pages and the tests that
# check every command has its page and its --help/--version.
set(GF_TOOLS gf-param gf-gimage gf-field gf-pack gf-view gf-inspect)

add_subdirectory(libgf)
add_subdirectory(tools)

install(DIRECTORY man/ DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 FILES_MATCHING PATTERN "*.1")

if(GF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GF_BUILD_BENCH)
  add_subdirectory(bench)
endif()
