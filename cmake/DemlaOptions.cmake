include(GNUInstallDirs)

# demla_options: an interface target every demla target links privately; it carries the
# warning flags, warnings-as-errors under CI, sanitizers and the native-arch switch.
add_library(demla_options INTERFACE)
add_library(demla::options ALIAS demla_options)

target_compile_options(demla_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align -Woverloaded-virtual
  -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
if(DEMLA_WARNINGS_AS_ERRORS)
  target_compile_options(demla_options INTERFACE -Werror)
endif()
if(DEMLA_SANITIZE)
  target_compile_options(demla_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(demla_options INTERFACE -fsanitize=address,undefined)
endif()
if(CMAKE_POSITION_INDEPENDENT_CODE)
  target_compile_options(demla_options INTERFACE -fno-semantic-interposition)
endif()
if(DEMLA_NATIVE)
  target_compile_options(demla_options INTERFACE -march=native)
endif()

# demla_add_library(<name> ALIAS <alias> SOURCES ... ): a library with public headers in
# include/ and internals in src/ (private include path, which tests may also use).
function(demla_add_library name)
  cmake_parse_arguments(ARG "" "ALIAS" "SOURCES" ${ARGN})
  if(ARG_SOURCES)
    add_library(${name} ${ARG_SOURCES})
    target_include_directories(${name}
      PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
      PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
    target_link_libraries(${name} PRIVATE demla::options)
  else()
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  endif()
  add_library(${ARG_ALIAS} ALIAS ${name})
endfunction()
