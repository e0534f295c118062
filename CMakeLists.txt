cmake_minimum_required(VERSION 3.20)
project(tangle C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(TG_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TG_OPENMP "Use OpenMP threads" ON)
option(TG_MPI "Build for MPI ranks (Open MPI): mpirun -np N (docs/architecture.md)" OFF)

# -ffp-contract=off: no fused multiply-adds, so results are the same bits
# whatever the compiler decides to fuse (restart and determinism tests).
# snprintf truncation is how long names are cut safely, so that warning is off.
# -fno-math-errno: sqrt need not set errno, so it compiles to one instruction
# (results are the same). -fno-trapping-math: a select may compute both arms
# (a divide or sqrt whose result is then discarded), which lets the pair pass
# be vectorised; every operation still rounds as IEEE says, so the results are
# the same bits.
add_compile_options(-Wall -Wextra -Werror -Wno-format-truncation -ffp-contract=off -fno-math-errno
                    -fno-trapping-math)
add_compile_definitions(_POSIX_C_SOURCE=200809L _DEFAULT_SOURCE)
set(CMAKE_C_FLAGS_RELEASE "-O2 -g")
if(TG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)

pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

# The default case is embedded in the library, so `tangle run` works anywhere.
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/quick_ini.c
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_SOURCE_DIR}/cases/quick.ini
          -DOUT=${CMAKE_BINARY_DIR}/quick_ini.c -DNAME=tg_quick_ini -P ${CMAKE_SOURCE_DIR}/cmake/embed.cmake
  DEPENDS ${CMAKE_SOURCE_DIR}/cases/quick.ini ${CMAKE_SOURCE_DIR}/cmake/embed.cmake)

# The engine, one folder per layer (docs/architecture.md); it never links cairo.
set(TG_LAYERS core physics space step bed io)
set(TG_LIB_SOURCES "")
foreach(layer ${TG_LAYERS})
  file(GLOB layer_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${layer}/*.c)
  list(APPEND TG_LIB_SOURCES ${layer_sources})
endforeach()
add_library(tangle STATIC ${TG_LIB_SOURCES} ${CMAKE_BINARY_DIR}/quick_ini.c)
target_include_directories(tangle PUBLIC include PRIVATE src)
target_link_libraries(tangle PUBLIC m PkgConfig::INIH)
# The pair pass at three instruction-set levels (src/step/pairs.h); contact.c
# picks the widest the processor has at run time. The icelake-server tuning
# makes GCC use hardware gathers, which its generic tuning avoids.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_definitions(tangle PRIVATE TG_SIMD_LEVELS=1)
  # the same for the bodies' first half step (src/physics/advance.h)
  foreach(kind step/pairs physics/advance)
    set_source_files_properties(${CMAKE_SOURCE_DIR}/src/${kind}_x86v3.c PROPERTIES
      COMPILE_OPTIONS "-march=x86-64-v3;-mtune=skylake")
    set_source_files_properties(${CMAKE_SOURCE_DIR}/src/${kind}_x86v4.c PROPERTIES
      COMPILE_OPTIONS "-march=x86-64-v4;-mtune=icelake-server;-mprefer-vector-width=512")
  endforeach()
endif()
if(TG_OPENMP)
  find_package(OpenMP REQUIRED)
  target_link_libraries(tangle PUBLIC OpenMP::OpenMP_C)
endif()
if(TG_MPI)
  find_package(MPI REQUIRED COMPONENTS C)
  target_link_libraries(tangle PUBLIC MPI::MPI_C)
  target_compile_definitions(tangle PUBLIC TG_MPI=1)
endif()

# Plots, renders and the snapshot reader: the only code that links cairo.
file(GLOB TG_VIZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/viz/*.c)
add_library(tangle_viz STATIC ${TG_VIZ_SOURCES})
target_include_directories(tangle_viz PUBLIC viz PRIVATE src)
target_link_libraries(tangle_viz PUBLIC tangle PkgConfig::CAIRO)

file(GLOB TG_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cli/*.c)
# The commit the program was built from, for the records a study keeps.
add_custom_target(tg_commit ALL
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/commit.c
          -P ${CMAKE_SOURCE_DIR}/cmake/commit.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/commit.c)
add_executable(tangle_cli ${TG_CLI_SOURCES} ${CMAKE_BINARY_DIR}/commit.c)
add_dependencies(tangle_cli tg_commit)
set_target_properties(tangle_cli PROPERTIES OUTPUT_NAME tangle)
target_include_directories(tangle_cli PRIVATE cli src/io)
target_link_libraries(tangle_cli PRIVATE tangle tangle_viz)

enable_testing()
file(GLOB TG_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/test_*.c)
list(REMOVE_ITEM TG_TESTS ${CMAKE_SOURCE_DIR}/tests/test_mpi.c)
foreach(src ${TG_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE src tests)
  target_link_libraries(${name} PRIVATE tangle tangle_viz)
  add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(${name} PROPERTIES TIMEOUT 600 ENVIRONMENT "TG_SOURCE_DIR=${CMAKE_SOURCE_DIR};TG_BINARY_DIR=${CMAKE_BINARY_DIR}")
endforeach()
# On ranks (the MPI build): one bed at 1 to 4 ranks (more than the cores:
# --oversubscribe) and at 2 threads per rank, against one process.
if(TG_MPI)
  add_executable(test_mpi tests/test_mpi.c)
  target_include_directories(test_mpi PRIVATE src tests)
  target_link_libraries(test_mpi PRIVATE tangle)
  foreach(run 1x1 2x1 3x1 4x1 2x2)
    string(REPLACE "x" ";" rt ${run})
    list(GET rt 0 ranks)
    list(GET rt 1 threads)
    add_test(NAME test_mpi_${ranks}ranks_${threads}threads
             COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${ranks}
                     $<TARGET_FILE:test_mpi> ${threads})
    # Open MPI refuses root unless told (CI's containers); ranks that share
    # cores must not spin at OpenMP's barriers
    set_tests_properties(test_mpi_${ranks}ranks_${threads}threads PROPERTIES TIMEOUT 900
      ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_WAIT_POLICY=PASSIVE")
  endforeach()
  # A case through fill, settle and discharge at 1 to 4 ranks, and stopped
  # at one rank count and resumed at another, against 1 rank and (given
  # TG_PLAIN_TANGLE, the build without MPI) one process
  set(TG_PLAIN_TANGLE "" CACHE FILEPATH "tangle of the build without MPI, for test_mpi_run")
  add_test(NAME test_mpi_run
           COMMAND sh ${CMAKE_SOURCE_DIR}/tests/test_mpi_run.sh $<TARGET_FILE:tangle_cli>
                   ${MPIEXEC_EXECUTABLE} ${TG_PLAIN_TANGLE})
  set_tests_properties(test_mpi_run PROPERTIES TIMEOUT 900
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_WAIT_POLICY=PASSIVE")
  add_executable(tangle_bench_mpi bench/mpi.c)
  target_include_directories(tangle_bench_mpi PRIVATE src)
  target_link_libraries(tangle_bench_mpi PRIVATE tangle)
endif()
# One process on a bed of HTR-PM's size (bench/htr.c: make bench-mpi)
add_executable(tangle_htr bench/htr.c)
target_link_libraries(tangle_htr PRIVATE tangle)
add_executable(tangle_bench bench/bench.c bench/machine.c)
target_include_directories(tangle_bench PRIVATE src)
target_link_libraries(tangle_bench PRIVATE tangle)

# The layers of docs/architecture.md: includes, calls, circles and names.
add_test(NAME layers COMMAND sh ${CMAKE_SOURCE_DIR}/tests/layers.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
