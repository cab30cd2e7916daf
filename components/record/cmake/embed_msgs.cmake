# Writes OUT: a C++ table {"pkg/msg/Name", R"(...)"} of the .msg files in MSGS (a ;-list of
# absolute paths .../<pkg>/msg/<Name>.msg). Run at configure time by components/record; the file is
# rewritten only when its content changes.
set(table "// Generated from idl/*/msg/*.msg by components/record/cmake/embed_msgs.cmake. Do not edit.\n")
foreach(msg ${MSGS})
  get_filename_component(name ${msg} NAME_WE)
  get_filename_component(dir ${msg} DIRECTORY)
  get_filename_component(pkg ${dir}/.. ABSOLUTE)
  get_filename_component(pkg ${pkg} NAME)
  file(READ ${msg} text)
  string(FIND "${text}" ")berthmsg\"" bad)
  if(NOT bad EQUAL -1)
    message(FATAL_ERROR "${msg} contains the raw string delimiter )berthmsg\"")
  endif()
  string(APPEND table "{\"${pkg}/msg/${name}\", R\"berthmsg(${text})berthmsg\"},\n")
endforeach()
file(WRITE ${OUT}.tmp "${table}")
configure_file(${OUT}.tmp ${OUT} COPYONLY)
