# libgf: the library every command is built on. Each area keeps its sources in
# its own block below; C++ appears only in the adapter files for C++-only
# libraries (OpenMesh, Draco, CGAL).

set(GF_SOURCES
  # core
  src/status.c
  src/atomic_file.c
  src/mesh.c
  src/mesh_validate.c
  src/mesh_topology.c
  src/mesh_io.c
  src/mesh_write.c
  src/mesh_io_openmesh.cpp
  src/mesh_io_draco.cpp
  # param (gf-param) - begin
  # param - end
  # gimage (gf-gimage) - begin
  src/gimage.c
  # gimage - end
  # field (gf-field) - begin
  # field - end
)

add_library(gf ${GF_SOURCES})
add_library(gf::gf ALIAS gf)
set_target_properties(gf PROPERTIES
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  OUTPUT_NAME gf)
target_compile_definitions(gf PRIVATE GF_BUILDING_LIBRARY)
target_include_directories(gf
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(gf PRIVATE
  OpenMeshCore draco::draco OpenEXR::OpenEXRCore PkgConfig::ZSTD
  CGAL::CGAL CGAL::Eigen3_support Threads::Threads m)

# OpenMesh logs to std streams; the adapter silences it. Its headers trip
# -Wextra, which is not ours to fix.
set_source_files_properties(src/mesh_io_openmesh.cpp src/mesh_io_draco.cpp
  PROPERTIES COMPILE_OPTIONS "-Wno-deprecated-copy;-Wno-unused-but-set-variable;-Wno-sign-compare")

if(BUILD_SHARED_LIBS)
  set(GF_PC_LIBS_PRIVATE "")
else()
  set(GF_PC_LIBS_PRIVATE "-lOpenMeshCore -ldraco -lOpenEXRCore -lzstd -lgmp -lmpfr -lstdc++ -lpthread -lm")
endif()
configure_file(${PROJECT_SOURCE_DIR}/cmake/gf.pc.in ${CMAKE_CURRENT_BINARY_DIR}/gf.pc @ONLY)

install(TARGETS gf EXPORT gfTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/gf DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gf.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
install(EXPORT gfTargets NAMESPACE gf:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gf)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/gfConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/gfConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gf)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/gfConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gfConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/gfConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gf)
