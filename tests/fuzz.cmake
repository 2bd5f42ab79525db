# Fuzz targets (tests/fuzz/fuzz_*.c). Every build replays each target's seed
# corpus and every crash input ever found (tests/fuzz/regressions/NAME) as a
# ctest; `make fuzz` builds the real libFuzzer binaries with clang
# (-DGF_FUZZ=ON) and runs each for a bounded time (scripts/fuzz.sh).
set(GF_FUZZ_TARGETS mesh gimage field gfp options scene gltf)
foreach(t IN LISTS GF_FUZZ_TARGETS)
  set(_src ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_${t}.c)
  add_executable(replay_${t} ${_src} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/replay_main.c)
  target_link_libraries(replay_${t} PRIVATE gf_internal m)
  if(t STREQUAL "options")
    target_link_libraries(replay_${t} PRIVATE gf_tool_common)
  endif()
  if(t STREQUAL "scene")
    target_sources(replay_${t} PRIVATE ${PROJECT_SOURCE_DIR}/tools/gf-view/scene.c)
    target_include_directories(replay_${t} PRIVATE ${PROJECT_SOURCE_DIR}/tools/gf-view)
  endif()
  add_test(NAME fuzz_replay_${t}
    COMMAND replay_${t} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${t}
            ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions/${t})
  set_tests_properties(fuzz_replay_${t} PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
  if(GF_FUZZ)
    add_executable(fuzz_${t} ${_src})
    target_link_libraries(fuzz_${t} PRIVATE gf_internal m)
    if(t STREQUAL "options")
      target_link_libraries(fuzz_${t} PRIVATE gf_tool_common)
    endif()
    if(t STREQUAL "scene")
      target_sources(fuzz_${t} PRIVATE ${PROJECT_SOURCE_DIR}/tools/gf-view/scene.c)
      target_include_directories(fuzz_${t} PRIVATE ${PROJECT_SOURCE_DIR}/tools/gf-view)
    endif()
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
