# Deterministic scenario generators (one program per world); see datasets/README.md.
file(GLOB gens CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/generators/*.cpp")
foreach(g ${gens})
  get_filename_component(n ${g} NAME_WE)
  add_executable(${n} ${g})
  target_link_libraries(${n} PRIVATE travex::robot)
  target_compile_options(${n} PRIVATE -Wall -Wextra -Wpedantic)
endforeach()
