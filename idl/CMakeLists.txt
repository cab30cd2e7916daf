# Generates C++ types for every IDL with fastddsgen -typeros2 (ROS 2 type names
# pkg::msg::dds_::Name_) into ${CMAKE_BINARY_DIR}/gen/<pkg>/msg at build time. Nothing generated
# is committed. One fastddsgen run for all files (one JVM start); its flat output is then sorted
# into per-package folders, because the generated headers include "pkg/msg/Name.h".
find_program(FASTDDSGEN fastddsgen REQUIRED)

file(GLOB_RECURSE BERTH_IDL_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/msg/*.idl)
set(gen_root ${CMAKE_BINARY_DIR}/gen)
set(gen_flat ${CMAKE_BINARY_DIR}/gen_flat)
set(outputs)
set(sources)
set(copy_cmds)
foreach(idl ${BERTH_IDL_FILES})
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${idl})
  get_filename_component(dir ${rel} DIRECTORY)
  get_filename_component(name ${rel} NAME_WE)
  foreach(suffix .h .cxx PubSubTypes.h PubSubTypes.cxx)
    list(APPEND outputs ${gen_root}/${dir}/${name}${suffix})
    list(APPEND copy_cmds COMMAND ${CMAKE_COMMAND} -E copy_if_different ${gen_flat}/${name}${suffix}
         ${gen_root}/${dir}/${name}${suffix})
  endforeach()
  list(APPEND sources ${gen_root}/${dir}/${name}.cxx ${gen_root}/${dir}/${name}PubSubTypes.cxx)
  list(APPEND mkdirs ${gen_root}/${dir})
endforeach()
list(REMOVE_DUPLICATES mkdirs)

add_custom_command(
  OUTPUT ${outputs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_flat} ${mkdirs}
  COMMAND ${FASTDDSGEN} -cs -typeros2 -replace -I ${CMAKE_CURRENT_SOURCE_DIR} -d ${gen_flat} ${BERTH_IDL_FILES}
  ${copy_cmds}
  DEPENDS ${BERTH_IDL_FILES}
  COMMENT "fastddsgen -typeros2: generating ROS 2-compatible types from idl/"
  VERBATIM)

add_library(berth_msgs_types STATIC ${sources})
target_include_directories(berth_msgs_types PUBLIC ${gen_root})
target_link_libraries(berth_msgs_types PUBLIC fastcdr fastrtps)
# Generated code is not ours to warn about.
target_compile_options(berth_msgs_types PRIVATE -w)
