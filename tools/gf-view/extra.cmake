# gf-view: OpenGL 3.3 core through EGL (headless snapshots) and GLFW (the
# window). Included by tools/CMakeLists.txt for the target gf-view.
#
# Run as a script (cmake -DDIR=... -DOUT=... -P extra.cmake), this same file
# embeds the GLSL sources of DIR/*.glsl into the C file OUT, one NUL-ended
# array per file: shaders/raster.vert.glsl becomes gfv_glsl_raster_vert.
if(CMAKE_SCRIPT_MODE_FILE)
  file(GLOB _files ${DIR}/*.glsl)
  list(SORT _files)
  set(_out "/* Generated from tools/gf-view/shaders by extra.cmake: do not edit. */\n")
  foreach(_f IN LISTS _files)
    get_filename_component(_name ${_f} NAME)
    string(REGEX REPLACE "\\.glsl$" "" _name ${_name})
    string(REGEX REPLACE "[^A-Za-z0-9]" "_" _name ${_name})
    file(READ ${_f} _hex HEX)
    string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," _hex "${_hex}")
    string(REGEX REPLACE "(0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,)" "\\1\n  " _hex "${_hex}")
    string(APPEND _out "const char gfv_glsl_${_name}[] = {\n  ${_hex}0x00};\n")
  endforeach()
  file(WRITE ${OUT}.tmp "${_out}")
  file(RENAME ${OUT}.tmp ${OUT})
  return()
endif()

set(OpenGL_GL_PREFERENCE GLVND)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(glfw3 3.3 QUIET)

set(_gfv_dir ${CMAKE_CURRENT_SOURCE_DIR}/gf-view)
file(GLOB _gfv_shaders ${_gfv_dir}/shaders/*.glsl)
set(_gfv_gen ${CMAKE_CURRENT_BINARY_DIR}/gf-view-gen/shaders_embed.c)
add_custom_command(OUTPUT ${_gfv_gen}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/gf-view-gen
  COMMAND ${CMAKE_COMMAND} -DDIR=${_gfv_dir}/shaders -DOUT=${_gfv_gen} -P ${_gfv_dir}/extra.cmake
  DEPENDS ${_gfv_shaders} ${_gfv_dir}/extra.cmake
  COMMENT "Embedding gf-view's shaders")
target_sources(gf-view PRIVATE ${_gfv_gen})
target_include_directories(gf-view PRIVATE ${_gfv_dir})
target_link_libraries(gf-view PRIVATE OpenGL::OpenGL OpenGL::EGL Threads::Threads OpenEXR::OpenEXRCore)
if(glfw3_FOUND)
  target_link_libraries(gf-view PRIVATE glfw)
else()
  message(STATUS "gf-view: GLFW not found, building without the interactive window")
  target_compile_definitions(gf-view PRIVATE GFV_NO_WINDOW)
endif()
