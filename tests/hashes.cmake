# Byte-identical outputs: the SHA-256 of every command's output on the test
# meshes (tests/data/output-hashes.sha256), at -j 1 and -j 2.
if(TARGET gf-pack AND TARGET gf-inspect)
  gf_command_test(cmd_output_hashes cmd_output_hashes.sh)
endif()

# The include rule of libgf's stage folders (docs/ARCHITECTURE.md).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME test_include_rule
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_include_rule.py ${PROJECT_SOURCE_DIR})
endif()
# Files of at most 900 lines, functions of at most 200, no gf__ names.
if(Python3_Interpreter_FOUND)
  add_test(NAME test_code_shape
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_code_shape.py ${PROJECT_SOURCE_DIR})
endif()
