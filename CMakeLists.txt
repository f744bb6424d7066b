# flowstep — graph-based normalizing-flow motion synthesis.
#
# Targets, one per folder:
#   flow          the model and motion library (Eigen; no OpenGL, no libtorch)
#   engine        the real-time runtime (GLFW, OpenGL 3.3 via glad, ImGui; knows nothing of flows)
#   flowstep      the application: CLI subcommands and the viewer (app/)
#   flowstep-train  the libtorch trainer (trainer/), built only when Torch is found
#   flowstep_tests  Catch2 tests, registered with ctest;  bench_*  Google Benchmark programs
cmake_minimum_required(VERSION 3.22)
project(flowstep LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

# The flow engine is memory-bound matrix-vector work: native code generation (wide SIMD, VNNI) pays.
option(FLOWSTEP_NATIVE "Compile for this machine's CPU (-march=native)" ON)
option(FLOWSTEP_BUILD_VIEWER "Build the OpenGL engine and viewer" ON)
option(FLOWSTEP_BUILD_TRAINER "Build the libtorch trainer when Torch is found" ON)
option(FLOWSTEP_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(FLOWSTEP_WERROR "Treat compiler warnings as errors (CI builds with it)" OFF)
option(FLOWSTEP_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; ASan + UBSan; scripts/fuzz.sh)" OFF)

# Rebuilds (and several build folders of one tree) reuse compiled objects where ccache is installed.
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_compile_options(-Wall -Wextra)
if(FLOWSTEP_WERROR)
  add_compile_options(-Werror)
endif()
# GCC 12 reports false -Wmaybe-uninitialized inside avx512fintrin.h when Eigen reductions inline.
if(CMAKE_CXX_COMPILER_ID STREQUAL GNU AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-maybe-uninitialized)
endif()
if(FLOWSTEP_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(libzip REQUIRED)
# glTF export (flow/exchange/gltf_export.cpp compiles the header-only library's implementation).
find_path(TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED DOC "libtinygltf-dev (scripts/install-deps.sh)")

# ---------------------------------------------------------------- flow
file(GLOB_RECURSE FLOW_SOURCES CONFIGURE_DEPENDS flow/*.cpp)
add_library(flow STATIC ${FLOW_SOURCES})
target_include_directories(flow PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flow PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE libzip::zip)
target_include_directories(flow SYSTEM PUBLIC ${TINYGLTF_INCLUDE_DIR})

# ---------------------------------------------------------------- engine
if(FLOWSTEP_BUILD_VIEWER)
  find_package(glfw3 3.3 REQUIRED)
  find_package(OpenGL REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
  pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
  find_program(GLAD_EXECUTABLE glad PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)

  # glad is generated at build time from Debian's python3-glad, never committed.
  set(GLAD_DIR ${CMAKE_BINARY_DIR}/glad)
  add_custom_command(
    OUTPUT ${GLAD_DIR}/src/gl.c ${GLAD_DIR}/include/glad/gl.h
    COMMAND ${GLAD_EXECUTABLE} --reproducible --quiet --api gl:core=3.3 --out-path ${GLAD_DIR} c
    COMMENT "Generating the OpenGL 3.3 core loader with glad")
  add_library(glad STATIC ${GLAD_DIR}/src/gl.c)
  target_include_directories(glad SYSTEM PUBLIC ${GLAD_DIR}/include)
  target_compile_options(glad PRIVATE -w)

  file(GLOB ENGINE_SOURCES CONFIGURE_DEPENDS engine/*.cpp)
  add_library(engine STATIC ${ENGINE_SOURCES})
  target_include_directories(engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  # sqrt without errno lets the compiler vectorize per-texel loops (engine/shadow_mask.cpp).
  target_compile_options(engine PRIVATE -fno-math-errno)
  target_link_libraries(engine PUBLIC glad glfw OpenGL::GL $<TARGET_NAME_IF_EXISTS:OpenGL::GLX> PkgConfig::IMGUI
                               PkgConfig::STB glm::glm)
  find_package(glm REQUIRED)
  target_compile_definitions(engine PUBLIC FLOWSTEP_SHADER_DIR="${CMAKE_CURRENT_SOURCE_DIR}/shaders"
                                           GLM_FORCE_SILENT_WARNINGS)
endif()

# ---------------------------------------------------------------- app
file(GLOB APP_SOURCES CONFIGURE_DEPENDS app/*.cpp)  # the command line; app/viewer/ only with the viewer
if(FLOWSTEP_BUILD_VIEWER)
  file(GLOB VIEWER_SOURCES CONFIGURE_DEPENDS app/viewer/*.cpp)
  list(APPEND APP_SOURCES ${VIEWER_SOURCES})
endif()
add_executable(flowstep ${APP_SOURCES})
target_link_libraries(flowstep PRIVATE flow CLI11::CLI11)
if(FLOWSTEP_BUILD_VIEWER)
  target_link_libraries(flowstep PRIVATE engine)
  target_compile_definitions(flowstep PRIVATE FLOWSTEP_HAS_VIEWER=1)
endif()
target_compile_definitions(flowstep PRIVATE FLOWSTEP_ASSET_DIR="${CMAKE_CURRENT_SOURCE_DIR}/assets")

# ---------------------------------------------------------------- trainer
set(FLOWSTEP_HAS_TRAINER OFF)
if(FLOWSTEP_BUILD_TRAINER)
  find_package(Torch QUIET)
  if(Torch_FOUND)
    set(FLOWSTEP_HAS_TRAINER ON)
    file(GLOB TRAIN_SOURCES CONFIGURE_DEPENDS trainer/*.cpp)
    list(FILTER TRAIN_SOURCES EXCLUDE REGEX "trainer/main\\.cpp$")
    add_library(flowtrain STATIC ${TRAIN_SOURCES})
    target_link_libraries(flowtrain PUBLIC flow ${TORCH_LIBRARIES})
    target_compile_options(flowtrain PRIVATE -Wno-unused-parameter)
    add_executable(flowstep-train trainer/main.cpp)
    target_link_libraries(flowstep-train PRIVATE flowtrain CLI11::CLI11)
  else()
    message(STATUS "Torch not found: flowstep-train is not built")
  endif()
endif()

# ---------------------------------------------------------------- tests
enable_testing()
find_package(Catch2 2 REQUIRED)
include(Catch)
# tests/<folder>/ mirrors flow/'s folders, tests/cli/ runs the executable; the trainer's and the viewer's
# tests are executables of their own, built only with the trainer and the viewer.
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS tests/catch_main.cpp tests/io/*.cpp tests/motion/*.cpp tests/exchange/*.cpp tests/model/*.cpp
     tests/eval/*.cpp tests/cli/*.cpp)
add_executable(flowstep_tests ${TEST_SOURCES})
target_link_libraries(flowstep_tests PRIVATE flow Catch2::Catch2 libzip::zip)  # libzip: hostile archives
target_compile_definitions(flowstep_tests PRIVATE
  FLOWSTEP_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  FLOWSTEP_BINARY_DIR="${CMAKE_BINARY_DIR}"
  FLOWSTEP_EXE="$<TARGET_FILE:flowstep>")
add_dependencies(flowstep_tests flowstep)
catch_discover_tests(flowstep_tests)
# The readers' and the command line's tests alone, for the sanitized build CI runs (scripts/sanitize.sh):
# every input a user hands flowstep goes through these; the rest of the suite runs unsanitized only,
# which keeps the second build within CI's time.
file(GLOB READER_TEST_SOURCES CONFIGURE_DEPENDS tests/catch_main.cpp tests/io/*.cpp tests/cli/*.cpp)
add_executable(flowstep_reader_tests EXCLUDE_FROM_ALL ${READER_TEST_SOURCES})
target_link_libraries(flowstep_reader_tests PRIVATE flow Catch2::Catch2 libzip::zip)
target_compile_definitions(flowstep_reader_tests PRIVATE
  FLOWSTEP_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  FLOWSTEP_BINARY_DIR="${CMAKE_BINARY_DIR}"
  FLOWSTEP_EXE="$<TARGET_FILE:flowstep>")
add_dependencies(flowstep_reader_tests flowstep)

# The one-way include rules (tests/include_rules.cmake); the second run proves a stray include is caught.
add_test(NAME include_rules COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR} -P
         ${CMAKE_CURRENT_SOURCE_DIR}/tests/include_rules.cmake)
add_test(NAME include_rules_catch_a_stray COMMAND ${CMAKE_COMMAND}
         -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/tests/fixtures/include_rules -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/include_rules.cmake)
set_tests_properties(include_rules_catch_a_stray PROPERTIES PASS_REGULAR_EXPRESSION
  "include rules: 3 broken.*app/stray.cpp includes app/viewer/viewer.h.*engine/stray.h includes flow/core/error.h.*flow/core/stray.h includes flow/io/npz.h")

if(FLOWSTEP_HAS_TRAINER)
  file(GLOB TRAIN_TEST_SOURCES CONFIGURE_DEPENDS tests/trainer/*.cpp tests/catch_main.cpp)
  if(TRAIN_TEST_SOURCES)
    add_executable(flowstep_train_tests ${TRAIN_TEST_SOURCES})
    target_link_libraries(flowstep_train_tests PRIVATE flowtrain Catch2::Catch2)
    target_compile_definitions(flowstep_train_tests PRIVATE
      FLOWSTEP_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}" FLOWSTEP_BINARY_DIR="${CMAKE_BINARY_DIR}"
      FLOWSTEP_TRAIN_EXE="$<TARGET_FILE:flowstep-train>")
    catch_discover_tests(flowstep_train_tests)
  endif()
endif()

if(FLOWSTEP_BUILD_VIEWER)
  file(GLOB VIEWER_TEST_SOURCES CONFIGURE_DEPENDS tests/viewer/*.cpp tests/catch_main.cpp)
  if(VIEWER_TEST_SOURCES)
    # The GL-free parts of the engine are tested directly; the rest through the viewer's executable.
    add_executable(flowstep_viewer_tests ${VIEWER_TEST_SOURCES} engine/shadow_mask.cpp engine/ui_damage.cpp)
    target_link_libraries(flowstep_viewer_tests PRIVATE flow Catch2::Catch2 PkgConfig::STB PkgConfig::IMGUI glm::glm)
    target_compile_options(flowstep_viewer_tests PRIVATE -fno-math-errno)
    target_compile_definitions(flowstep_viewer_tests PRIVATE
      FLOWSTEP_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}" FLOWSTEP_BINARY_DIR="${CMAKE_BINARY_DIR}"
      FLOWSTEP_EXE="$<TARGET_FILE:flowstep>")
    add_dependencies(flowstep_viewer_tests flowstep)
    catch_discover_tests(flowstep_viewer_tests PROPERTIES LABELS viewer)
  endif()
endif()

if(FLOWSTEP_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# ---------------------------------------------------------------- benchmarks
if(FLOWSTEP_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS bench/bench_*.cpp)
    foreach(src ${BENCH_SOURCES})
      get_filename_component(name ${src} NAME_WE)
      if(name MATCHES "torch" AND NOT FLOWSTEP_HAS_TRAINER)
        continue()
      endif()
      add_executable(${name} ${src})
      target_link_libraries(${name} PRIVATE flow benchmark::benchmark)
      if(name MATCHES "torch")
        target_link_libraries(${name} PRIVATE flowtrain)
      endif()
      target_compile_definitions(${name} PRIVATE FLOWSTEP_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
    endforeach()
  endif()
endif()
