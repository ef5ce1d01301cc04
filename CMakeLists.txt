cmake_minimum_required(VERSION 3.18)
project(vedem VERSION 0.1.0 LANGUAGES C CXX)

# vedem: implicit viscoelastic DEM for asphalt mastics and mixtures.
# Every module under src/<module>/ is its own static library that links only the modules to its
# left in the data flow (docs/DESIGN.md section 3): a module that reaches back fails to link.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VEDEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VEDEM_BUILD_TESTS "Build the Catch2 tests and verification cases" ON)

add_compile_options(-Wall -Wextra)
if(VEDEM_SANITIZE)
  # float-cast-overflow (a double out of range converted to an integer) is not part of
  # -fsanitize=undefined; it is what turned diameter_m = 1e10 into a 4-particle specimen.
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined,float-cast-overflow)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

find_package(SUNDIALS 6.4 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CHOLMOD REQUIRED)
find_package(VoroPP REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(NLopt REQUIRED)
# PETSc (Debian libpetsc-real-dev): conjugate gradients with algebraic multigrid (GAMG, hypre's
# BoomerAMG) for particle systems too large for one Cholesky factor (linear_solver = "amg").
find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET petsc)
find_package(MPI REQUIRED COMPONENTS C)  # PETSc's headers include mpi.h
# bench/<name>.cpp -> bench_<name>: benchmarks, run by hand (they print tables and write results).
file(GLOB bench_srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp")
foreach(src ${bench_srcs})
  get_filename_component(name "${src}" NAME_WE)
  add_executable(bench_${name} ${src})
  target_link_libraries(bench_${name} PRIVATE vedem)
endforeach()

# examples/studies/<name>.cpp -> example_<name>: the seed studies as programs (examples/README.md).
file(GLOB study_srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/examples/studies/*.cpp")
foreach(src ${study_srcs})
  get_filename_component(name "${src}" NAME_WE)
  add_executable(example_${name} ${src})
  target_link_libraries(example_${name} PRIVATE vedem)
endforeach()

if(VEDEM_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
  include(CTest)
  include(Catch)
endif()

# vedem_module(NAME [DIR path] [RECURSE] [DEPS ...]): a static library from src/DIR/*.cpp (DIR
# defaults to NAME; RECURSE takes the .cpp files of its subfolders too, one folder per command).
function(vedem_module name)
  cmake_parse_arguments(M "RECURSE" "DIR" "DEPS" ${ARGN})
  if(NOT M_DIR)
    set(M_DIR ${name})
  endif()
  if(M_RECURSE)
    file(GLOB_RECURSE srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/${M_DIR}/*.cpp")
  else()
    file(GLOB srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/${M_DIR}/*.cpp")
  endif()
  if(srcs)
    add_library(vedem_${name} STATIC ${srcs})
    target_include_directories(vedem_${name}
      PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include"
      PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
    target_link_libraries(vedem_${name} PUBLIC ${M_DEPS})
  else()  # a module with headers only (or not yet begun)
    add_library(vedem_${name} INTERFACE)
    target_include_directories(vedem_${name} INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}/include")
    target_link_libraries(vedem_${name} INTERFACE ${M_DEPS})
  endif()
endfunction()

vedem_module(core)
vedem_module(rheology   DEPS vedem_core)
vedem_module(contact    DEPS vedem_rheology)
vedem_module(specimen   DEPS vedem_core VoroPP::VoroPP)
vedem_module(system     DEPS vedem_contact vedem_specimen Eigen3::Eigen)
vedem_module(integrate  DEPS vedem_system SUNDIALS::cvode_shared SUNDIALS::sunlinsolklu_shared
                             SUNDIALS::sunmatrixsparse_shared SUNDIALS::nvecserial_shared
                             SuiteSparse::CHOLMOD SuiteSparse::KLU PkgConfig::PETSC
                             MPI::MPI_C)
vedem_module(experiment DEPS vedem_integrate)
# io: file formats that do not need the DEM (material file, JSON/CSV writing, atomic writes).
vedem_module(io         DEPS vedem_rheology tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
vedem_module(calibrate  DEPS vedem_io Eigen3::Eigen NLopt::nlopt)
vedem_module(diagnose   DEPS vedem_calibrate vedem_experiment)
# scenario: reading, validating and building scenario files (specimen, plates, bond laws).
vedem_module(scenario   DEPS vedem_io vedem_experiment)
# run: the machinery every command shares (work queue over threads and MPI ranks, checkpoints,
# summaries, plots, the assembled-system report).
vedem_module(run        DEPS vedem_scenario vedem_experiment)
# diagnose_dem: the DEM-level diagnosis (src/diagnose/dem/): a diagnosis carried to the DEM of a
# scenario's specimen (bonds, delta, error budget, Model I calibration, aggregate phase).
vedem_module(diagnose_dem DIR diagnose/dem DEPS vedem_run vedem_diagnose)
# commands: one folder per command (src/commands/<command>/), each running it and writing its
# outputs; the program in apps/vedem only parses command lines into their options.
vedem_module(commands   RECURSE DEPS vedem_run vedem_diagnose_dem)
# `vedem mscr` reads the shipped constants (data/mscr_constants.toml) from the source tree unless
# --constants names another file.
target_compile_definitions(vedem_commands PRIVATE VEDEM_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
# Optional MPI (Debian libopenmpi-dev): `mpirun -n N vedem simulate ...` spreads the work items over
# the ranks (run/work_queue.hpp). Without it the program runs on one process.
option(VEDEM_MPI "Use MPI when it is found" ON)
if(VEDEM_MPI)
  find_package(MPI COMPONENTS C)
  if(MPI_C_FOUND)
    target_link_libraries(vedem_run PUBLIC MPI::MPI_C)
    target_compile_definitions(vedem_run PRIVATE VEDEM_HAVE_MPI)
  endif()
endif()

add_library(vedem INTERFACE)
target_link_libraries(vedem INTERFACE vedem_commands)

file(GLOB app_srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/apps/vedem/*.cpp")
if(app_srcs)
  add_executable(vedem_cli ${app_srcs})
  set_target_properties(vedem_cli PROPERTIES OUTPUT_NAME vedem)
  target_link_libraries(vedem_cli PRIVATE vedem CLI11::CLI11)
endif()

if(VEDEM_BUILD_TESTS)
  add_library(vedem_catch_main OBJECT tests/catch_main.cpp)
  target_link_libraries(vedem_catch_main PUBLIC Catch2::Catch2)
  # tests/<module>/*.cpp -> test_<module>; verification/<module>/*.cpp -> verify_<module>.
  foreach(kind test verify)
    if(kind STREQUAL "test")
      set(dir tests)
    else()
      set(dir verification)
    endif()
    file(GLOB subdirs LIST_DIRECTORIES true "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*")
    foreach(sub ${subdirs})
      if(IS_DIRECTORY "${sub}")
        get_filename_component(mod "${sub}" NAME)
        file(GLOB tsrcs CONFIGURE_DEPENDS "${sub}/*.cpp")
        if(tsrcs)
          add_executable(${kind}_${mod} ${tsrcs} $<TARGET_OBJECTS:vedem_catch_main>)
          target_link_libraries(${kind}_${mod} PRIVATE vedem_${mod} Catch2::Catch2)
          if(kind STREQUAL "verify")  # verification cases may integrate with CVODE directly
            target_link_libraries(${kind}_${mod} PRIVATE SUNDIALS::cvode_shared
              SUNDIALS::sunlinsolklu_shared SUNDIALS::sunmatrixsparse_shared SUNDIALS::nvecserial_shared)
          endif()
          target_compile_definitions(${kind}_${mod} PRIVATE
            VEDEM_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
          set(spec "")
          if(kind STREQUAL "test" AND mod STREQUAL "commands")
            # The program tests run the vedem executable built beside them (program.hpp) and fail
            # when it is missing: building them builds it.
            if(TARGET vedem_cli)
              add_dependencies(${kind}_${mod} vedem_cli)
            endif()
            # The [mpi] tests run 2 ranks and fail without MPI; a build without MPI leaves them out.
            if(NOT (VEDEM_MPI AND MPI_C_FOUND))
              set(spec TEST_SPEC "~[mpi]")
              message(STATUS "vedem is built without MPI: the [mpi] program tests are not registered")
            endif()
          endif()
          catch_discover_tests(${kind}_${mod} ${spec}
            TEST_PREFIX "${kind}_${mod}: " PROPERTIES LABELS ${kind})
        endif()
      endif()
    endforeach()
  endforeach()
endif()
