# IVES: in-wheel-motor EV vertical-dynamics laboratory (see README.md).
cmake_minimum_required(VERSION 3.16)
project(ives VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(IVES_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(IVES_WERROR "Treat warnings as errors" ON)
option(IVES_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang; bench/fuzz.sh)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(IVES_WERROR)
  add_compile_options(-Werror)
endif()
# POSIX 2008 + XSI: clock_gettime, strtok_r, mkdir, signals, M_PI.
add_compile_definitions(_XOPEN_SOURCE=700)
if(IVES_SANITIZE)
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()
if(IVES_FUZZ)
  # coverage for libFuzzer in every library the harnesses link; float-cast-overflow
  # as in the sanitizer build (gcc leaves it out of "undefined")
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined,float-cast-overflow -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_package(SUNDIALS REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET libcjson)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
pkg_check_modules(LAPACKE REQUIRED IMPORTED_TARGET lapacke)
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt)

enable_testing()

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(services)
add_subdirectory(tests)
add_subdirectory(bench)
add_subdirectory(docs/examples)
