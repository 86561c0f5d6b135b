cmake_minimum_required(VERSION 3.16)
project(liggghts-mr CXX)

# liggghts-mr: LIGGGHTS 3.8 with the mr/ styles of this project registered.
# By default it builds against Debian's LIGGGHTS (packages liggghts,
# libliggghts-dev); point LIGGGHTS_INCLUDE_DIR / LIGGGHTS_LIBRARY at your own
# build of LIGGGHTS-PUBLIC 3.8 to use that instead.

set(LIGGGHTS_INCLUDE_DIR "/usr/include/liggghts" CACHE PATH "LIGGGHTS headers (lammps.h, fix.h, ...)")
set(LIGGGHTS_LIBRARY "" CACHE FILEPATH "LIGGGHTS library (libliggghts.so); empty: search the system")
option(MR_BUILD_TESTS "Build the C++ unit tests of the physics kernels (needs GoogleTest)" ON)
set(MR_PYTHON "${CMAKE_SOURCE_DIR}/.venv/bin/python" CACHE FILEPATH
    "The Python of the decks' shell-outs (python -m mrpost ...): the venv scripts/setup.sh makes")
set(MR_DECKS "${CMAKE_SOURCE_DIR}/input_decks" CACHE PATH
    "The decks' folder (in.shear_cell and its shear_cell/ include files): the decks' default -var mrdir")
option(MR_NATIVE "Compile for this machine's CPU (-march=native: AVX2/AVX-512 in the pair loop)" OFF)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 11)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(MPI REQUIRED COMPONENTS CXX)

if(NOT EXISTS "${LIGGGHTS_INCLUDE_DIR}/lammps.h")
  message(FATAL_ERROR "lammps.h not found in LIGGGHTS_INCLUDE_DIR=${LIGGGHTS_INCLUDE_DIR}; "
                      "install libliggghts-dev or set -DLIGGGHTS_INCLUDE_DIR=...")
endif()
if(NOT LIGGGHTS_LIBRARY)
  find_library(LIGGGHTS_LIBRARY_FOUND NAMES liggghts REQUIRED)
  set(LIGGGHTS_LIB "${LIGGGHTS_LIBRARY_FOUND}")
else()
  set(LIGGGHTS_LIB "${LIGGGHTS_LIBRARY}")
endif()
message(STATUS "LIGGGHTS headers: ${LIGGGHTS_INCLUDE_DIR}")
message(STATUS "LIGGGHTS library: ${LIGGGHTS_LIB}")

# VTK: LIGGGHTS' own dump custom/vtk comes with libliggghts (Debian links it to VTK 9);
# no style here includes a VTK header, so the build does not look for VTK.

# The physics kernels: no LIGGGHTS dependency (the halo's exchange uses MPI).
add_library(mr_kernels STATIC src_plugin/mr_magnetization.cpp src_plugin/mr_curve_table.cpp src_plugin/mr_images.cpp
  src_plugin/mr_local_field.cpp
  src_plugin/mr_anderson.cpp src_plugin/mr_halo.cpp src_plugin/mr_film_solve.cpp
  src_plugin/mr_halo_exchange.cpp src_plugin/mr_two_sphere.cpp src_plugin/mr_record.cpp
  src_plugin/mr_near_field.cpp src_plugin/mr_near_field_table.cpp)
target_include_directories(mr_kernels PUBLIC src_plugin)
# errno is never read: sqrt and the like inline (as in the styles, below)
target_compile_options(mr_kernels PRIVATE -fno-math-errno -fopenmp-simd)
target_link_libraries(mr_kernels PUBLIC MPI::MPI_CXX)
set_target_properties(mr_kernels PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(liggghts-mr
  src_plugin/main.cpp
  src_plugin/mr_register.cpp
  src_plugin/mr_args.cpp
  src_plugin/mr_keywords.cpp
  src_plugin/mr_pair_tables.cpp
  src_plugin/mr_links.cpp
  src_plugin/mr_dipole_settings.cpp
  src_plugin/mr_magnetize_settings.cpp
  src_plugin/fix_mr_magnetize.cpp
  src_plugin/fix_mr_magnetize_images.cpp
  src_plugin/fix_mr_faxen.cpp
  src_plugin/fix_mr_signals.cpp
  src_plugin/pair_mr_dipole.cpp
  src_plugin/pair_mr_dipole_halo.cpp
  src_plugin/pair_mr_dipole_near.cpp
  src_plugin/pair_mr_lubrication.cpp
  src_plugin/compute_mr_stress.cpp
  src_plugin/compute_mr_stresslet.cpp
  src_plugin/compute_mr_pair.cpp)
target_include_directories(liggghts-mr PRIVATE src_plugin ${LIGGGHTS_INCLUDE_DIR})
# the binary predefines the index variables mr_python and mr_decks (the decks' default
# -var python and -var mrdir)
set_property(SOURCE src_plugin/main.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             "MR_PYTHON=\"${MR_PYTHON}\"" "MR_DECKS=\"${MR_DECKS}\"")
target_link_libraries(liggghts-mr PRIVATE mr_kernels ${LIGGGHTS_LIB} MPI::MPI_CXX)
target_compile_options(liggghts-mr PRIVATE -Wall -Wextra -Wno-unused-parameter)
# errno is never read here; without this flag sqrt() keeps the pair loop scalar
target_compile_options(liggghts-mr PRIVATE -fno-math-errno)
if(MR_NATIVE)
  target_compile_options(liggghts-mr PRIVATE -march=native)
endif()
install(TARGETS liggghts-mr RUNTIME DESTINATION bin)

if(MR_BUILD_TESTS)
  find_package(GTest REQUIRED)
  add_executable(mr_kernel_tests tests/cpp/test_magnetization.cpp tests/cpp/test_dipole.cpp
  tests/cpp/test_curve_table.cpp tests/cpp/test_images.cpp
  tests/cpp/test_faxen.cpp tests/cpp/test_two_sphere.cpp tests/cpp/test_near_field.cpp
  tests/cpp/test_near_field_table.cpp)
  target_link_libraries(mr_kernel_tests PRIVATE mr_kernels GTest::gtest GTest::gtest_main)
  enable_testing()
  add_test(NAME mr_kernel_tests COMMAND mr_kernel_tests)
  add_executable(mr_solver_tests tests/cpp/test_solvers.cpp tests/cpp/test_halo.cpp)
  target_link_libraries(mr_solver_tests PRIVATE mr_kernels GTest::gtest GTest::gtest_main)
  add_test(NAME mr_solver_tests COMMAND mr_solver_tests)
  add_executable(mr_lubrication_tests tests/cpp/test_lubrication.cpp)
  target_link_libraries(mr_lubrication_tests PRIVATE mr_kernels GTest::gtest GTest::gtest_main)
  add_test(NAME mr_lubrication_tests COMMAND mr_lubrication_tests)
  # the pair engine (mr_pair_engine.h) with the lubrication and the dipole kernels: built with the pairs'
  # options, so that its loops are the ones the pair runs
  add_executable(mr_pair_engine_tests tests/cpp/test_pair_engine.cpp tests/cpp/test_dipole_engine.cpp)
  target_link_libraries(mr_pair_engine_tests PRIVATE mr_kernels GTest::gtest GTest::gtest_main)
  target_compile_options(mr_pair_engine_tests PRIVATE -fno-math-errno)
  add_test(NAME mr_pair_engine_tests COMMAND mr_pair_engine_tests)
  # the far-field and Krylov kernels (header-only; doc/far_field.md)
  add_executable(mr_farfield_krylov_tests tests/cpp/test_farfield.cpp tests/cpp/test_krylov.cpp
    tests/cpp/test_film_krylov.cpp tests/cpp/test_film_solve.cpp)
  target_link_libraries(mr_farfield_krylov_tests PRIVATE mr_kernels GTest::gtest GTest::gtest_main)
  add_test(NAME mr_farfield_krylov_tests COMMAND mr_farfield_krylov_tests)
endif()
