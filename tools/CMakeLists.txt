# The commands: each is tools/NAME/main.c over libgf's public API and the
# shared plumbing in common/. GF_TOOLS (top level) lists them.
file(GLOB _common_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/common/*.c)
add_library(gf_tool_common STATIC ${_common_sources})
target_include_directories(gf_tool_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(gf_tool_common PUBLIC gf PNG::PNG m)

foreach(t IN LISTS GF_TOOLS)
  file(GLOB _extra_sources ${CMAKE_CURRENT_SOURCE_DIR}/${t}/*.c)
  add_executable(${t} ${_extra_sources})
  target_link_libraries(${t} PRIVATE gf_tool_common gf m)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${t}/extra.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${t}/extra.cmake)
  endif()
  install(TARGETS ${t} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()
