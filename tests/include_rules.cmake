# include_rules.cmake — the tree's one-way include rules, checked by ctest (test `include_rules`).
#   cmake -DROOT=<tree> -P tests/include_rules.cmake   fails, naming every include that breaks a rule:
#   flow/core    no other folder            flow/io      core
#   flow/motion  core, io                   flow/exchange core, io, motion
#   flow/model   core, io, motion           flow/eval    any flow folder
#   flow/        never engine/, app/ or trainer/
#   engine/      never flow/, app/ or trainer/
#   trainer/     included only by itself, its benches (bench/bench_torch_*.cpp, built with the trainer)
#                and its tests (tests/trainer/)
#   bench/       never tests/ (what tests and benchmarks share lives in flow/)
#   app/viewer/  included only by itself, app/cmd_view.cpp (the `view` command) and tests/viewer/
# Only quoted includes rooted at the repository (the one include root) are rules; <...> are libraries.
if(NOT ROOT)
  message(FATAL_ERROR "include_rules.cmake: pass -DROOT=<repository root>")
endif()

set(allowed_core core)
set(allowed_io core io)
set(allowed_motion core io motion)
set(allowed_exchange core io motion exchange)
set(allowed_model core io motion model)
set(allowed_eval core io motion exchange model eval)

file(GLOB_RECURSE sources RELATIVE ${ROOT} LIST_DIRECTORIES false
     ${ROOT}/flow/*.h ${ROOT}/flow/*.cpp ${ROOT}/engine/*.h ${ROOT}/engine/*.cpp ${ROOT}/app/*.h ${ROOT}/app/*.cpp
     ${ROOT}/trainer/*.h ${ROOT}/trainer/*.cpp ${ROOT}/tests/*.h ${ROOT}/tests/*.cpp ${ROOT}/bench/*.h
     ${ROOT}/bench/*.cpp)
list(FILTER sources EXCLUDE REGEX "^tests/fixtures/")  # the stray includes that prove the check
if(NOT sources)
  message(FATAL_ERROR "include_rules.cmake: no sources under ${ROOT}")
endif()

set(broken "")
foreach(source ${sources})
  string(REGEX MATCH "^[^/]+" area ${source})
  set(folder "")
  if(area STREQUAL "flow")
    string(REGEX MATCH "^flow/([^/]+)/" _ ${source})
    set(folder ${CMAKE_MATCH_1})
    if(NOT DEFINED allowed_${folder})
      list(APPEND broken "${source}: flow/ files live in a folder (core, io, motion, exchange, model, eval)")
      continue()
    endif()
  endif()
  file(STRINGS ${ROOT}/${source} lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"")
  foreach(line ${lines})
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*\"([^\"]+)\".*" "\\1" included "${line}")
    string(REGEX MATCH "^[^/]+" top "${included}")
    set(why "")
    if(area STREQUAL "flow")
      if(top MATCHES "^(engine|app|trainer)$")
        set(why "flow/ never includes ${top}/")
      elseif(top STREQUAL "flow")
        string(REGEX MATCH "^flow/([^/]+)/" _ "${included}")
        list(FIND allowed_${folder} "${CMAKE_MATCH_1}" found)
        if(found EQUAL -1)
          list(JOIN allowed_${folder} ", " folders)
          set(why "flow/${folder} may include only flow/{${folders}}")
        endif()
      endif()
    elseif(area STREQUAL "engine" AND top MATCHES "^(flow|app|trainer)$")
      set(why "engine/ never includes ${top}/")
    elseif(area STREQUAL "bench" AND top STREQUAL "tests")
      set(why "bench/ never includes tests/")
    endif()
    if(top STREQUAL "trainer" AND NOT area STREQUAL "trainer" AND NOT source MATCHES "^bench/bench_torch_[^/]*\\.cpp$"
       AND NOT source MATCHES "^tests/trainer/")
      set(why "only trainer/, its benches and its tests include trainer/")
    endif()
    if(included MATCHES "^app/viewer/" AND NOT source MATCHES "^(app/viewer/|tests/viewer/|app/cmd_view\\.cpp$)")
      set(why "only app/viewer/, app/cmd_view.cpp and tests/viewer/ include app/viewer/")
    endif()
    if(why)
      list(APPEND broken "${source} includes ${included}: ${why}")
    endif()
  endforeach()
endforeach()

if(broken)
  list(LENGTH broken count)
  list(JOIN broken "\n  " text)
  message(FATAL_ERROR "include rules: ${count} broken\n  ${text}")
endif()
list(LENGTH sources count)
message(STATUS "include rules: ${count} files, all rules kept")
