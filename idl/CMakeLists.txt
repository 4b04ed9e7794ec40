# The topic types, generated with Cyclone DDS's idlc (C; the components include the C headers) and compiled
# once into vpsc_msgs, which every component links.
idlc_generate(TARGET vpsc_msgs_idl FILES ${CMAKE_CURRENT_SOURCE_DIR}/vpsc_msgs.idl DEFAULT_EXTENSIBILITY final)
add_library(vpsc_msgs STATIC)
target_link_libraries(vpsc_msgs PUBLIC vpsc_msgs_idl CycloneDDS::ddsc)
set_target_properties(vpsc_msgs PROPERTIES LINKER_LANGUAGE C POSITION_INDEPENDENT_CODE ON)
# The generated C is not ours to fix: no project warnings on it.
target_compile_options(vpsc_msgs PRIVATE -w)
