# Deterministic scenario generators (one program per world); see datasets/README.md.
file(GLOB gens CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/generators/*.cpp")
foreach(g ${gens})
  get_filename_component(n ${g} NAME_WE)
  add_executable(${n} ${g})
  target_link_libraries(${n} PRIVATE travex::robot)
  target_compile_options(${n} PRIVATE -Wall -Wextra -Wpedantic)
endforeach()

# The shipped data, for the installed executables (tools/src/Datasets.hpp): each world folder
# (world-format.md's four files) and the example terrain rules, under share/travex/datasets/ in
# datasets/'s layout. Not the generators (build tools) nor the previews beside the world folders.
if(TRAVEX_INSTALL)
  file(GLOB world_yamls CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/worlds/*/world.yaml")
  foreach(yaml ${world_yamls})
    get_filename_component(world ${yaml} DIRECTORY)
    install(DIRECTORY ${world} DESTINATION ${CMAKE_INSTALL_DATADIR}/travex/datasets/worlds)
  endforeach()
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/terrain-rules
          DESTINATION ${CMAKE_INSTALL_DATADIR}/travex/datasets)
endif()
