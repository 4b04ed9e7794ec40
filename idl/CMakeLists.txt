# The topic types, generated with Cyclone DDS's idlc (C; the components include the C headers) and compiled
# once into vpsc_msgs, which every component links.
idlc_generate(TARGET vpsc_msgs_idl FILES ${CMAKE_CURRENT_SOURCE_DIR}/vpsc_msgs.idl DEFAULT_EXTENSIBILITY final)
add_library(vpsc_msgs STATIC)
# PRIVATE: idlc_generate's target carries the generated .c as INTERFACE sources, which a PUBLIC link would
# hand on to (and compile again in) every consumer; consumers need only the header directory.
target_link_libraries(vpsc_msgs PRIVATE vpsc_msgs_idl PUBLIC CycloneDDS::ddsc)
target_include_directories(vpsc_msgs PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
set_target_properties(vpsc_msgs PROPERTIES LINKER_LANGUAGE C POSITION_INDEPENDENT_CODE ON)
# The generated C is not ours to fix: no project warnings on it.
target_compile_options(vpsc_msgs PRIVATE -w)

# The IDL text itself, compiled in: vpsc-bag stores it as each recorded type's MCAP schema (encoding omgidl),
# so that any MCAP reader can decode our recordings with nothing but the file.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/vpsc_msgs.idl VPSC_MSGS_IDL_TEXT)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/idl_text.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/vpsc_msgs_idl_text.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vpsc_msgs.idl)
add_library(vpsc_msgs_idl_text STATIC ${CMAKE_CURRENT_BINARY_DIR}/vpsc_msgs_idl_text.cpp)
