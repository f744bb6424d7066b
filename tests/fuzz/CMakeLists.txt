# tests/fuzz — libFuzzer targets for every reader, built with AddressSanitizer and UBSan
# (-DFLOWSTEP_FUZZ=ON with clang; scripts/fuzz.sh builds and runs them). Only the flow/ folders the readers
# need (core, io, motion, exchange, model) are compiled, so the sanitized build stays a few minutes on 2 cores.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES Clang)
  message(FATAL_ERROR "FLOWSTEP_FUZZ needs clang (CXX=clang++ CC=clang)")
endif()

set(FUZZ_SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -O1)
file(GLOB FUZZ_FLOW_SOURCES CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/flow/core/*.cpp ${PROJECT_SOURCE_DIR}/flow/io/*.cpp
  ${PROJECT_SOURCE_DIR}/flow/motion/*.cpp ${PROJECT_SOURCE_DIR}/flow/exchange/*.cpp ${PROJECT_SOURCE_DIR}/flow/model/*.cpp
  ${PROJECT_SOURCE_DIR}/flow/model/layers/*.cpp)
add_library(flow_fuzz STATIC EXCLUDE_FROM_ALL ${FUZZ_FLOW_SOURCES})
target_include_directories(flow_fuzz PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(flow_fuzz PUBLIC ${FUZZ_SANITIZE} PRIVATE -fsanitize=fuzzer-no-link)
target_link_options(flow_fuzz PUBLIC -fsanitize=address,undefined)
target_link_libraries(flow_fuzz PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE libzip::zip)

set(FLOWSTEP_FUZZERS fuzz_bvh fuzz_npz fuzz_safetensors fuzz_csv)
foreach(name ${FLOWSTEP_FUZZERS})
  add_executable(${name} EXCLUDE_FROM_ALL ${name}.cpp)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE flow_fuzz)
endforeach()
add_executable(fuzz_make_seeds EXCLUDE_FROM_ALL make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE flow_fuzz libzip::zip)
add_custom_target(fuzzers DEPENDS ${FLOWSTEP_FUZZERS} fuzz_make_seeds)
