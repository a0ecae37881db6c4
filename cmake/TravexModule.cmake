# travex_module(NAME PUBLIC_DEPS ... PRIVATE_DEPS ...): one library per module folder, sources
# globbed from src/*.cpp (CONFIGURE_DEPENDS picks up new files), public headers in
# include/travex/<module>/. A module with no sources yet is an interface library.
#
# With TRAVEX_INSTALL on, each module is installed (the library, its include/ tree) into the
# travexTargets export set under EXPORT_NAME <module>, so the installed travex::<module>
# (cmake/travexConfig.cmake.in) names the same target as the in-tree alias. SYSTEM_INCLUDES are
# build-tree only: the packages they come from (OpenCV) put the same directories on their own
# imported targets.
function(travex_module name)
  cmake_parse_arguments(ARG "" "" "PUBLIC_DEPS;PRIVATE_DEPS;SYSTEM_INCLUDES" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
  set(includes $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  if(srcs)
    add_library(travex_${name} STATIC ${srcs})
    target_include_directories(travex_${name} PUBLIC ${includes})
    target_link_libraries(travex_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
    target_compile_options(travex_${name} PRIVATE -Wall -Wextra -Wpedantic)
    set_target_properties(travex_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    if(ARG_SYSTEM_INCLUDES)
      target_include_directories(travex_${name} SYSTEM PUBLIC
                                 "$<BUILD_INTERFACE:${ARG_SYSTEM_INCLUDES}>")
    endif()
  else()
    add_library(travex_${name} INTERFACE)
    target_include_directories(travex_${name} INTERFACE ${includes})
    target_link_libraries(travex_${name} INTERFACE ${ARG_PUBLIC_DEPS})
    if(ARG_SYSTEM_INCLUDES)
      target_include_directories(travex_${name} SYSTEM INTERFACE
                                 "$<BUILD_INTERFACE:${ARG_SYSTEM_INCLUDES}>")
    endif()
  endif()
  add_library(travex::${name} ALIAS travex_${name})
  travex_install_module(travex_${name} ${name})
endfunction()

# travex_install_module(TARGET NAME): installs TARGET (a module library) as travex::NAME and the
# module folder's include/ tree (travex/<module>/… headers) under the install prefix; nothing when
# TRAVEX_INSTALL is off.
function(travex_install_module target name)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  if(NOT TRAVEX_INSTALL)
    return()
  endif()
  install(TARGETS ${target} EXPORT travexTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
