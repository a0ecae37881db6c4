# One test executable per module (tests/<module>/*Test.cpp), discovered by ctest.
find_package(GTest REQUIRED)
include(GoogleTest)
foreach(mod core perception mapping learning planning robot tools)
  file(GLOB srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${mod}/*.cpp")
  if(NOT srcs)
    continue()
  endif()
  add_executable(test_${mod} ${srcs})
  if(mod STREQUAL "core")
    target_link_libraries(test_${mod} PRIVATE travex::core GTest::gtest_main)
  elseif(mod STREQUAL "tools")
    target_link_libraries(test_${mod} PRIVATE travex::robot GTest::gtest_main)
    add_dependencies(test_${mod} travex)
  else()
    target_link_libraries(test_${mod} PRIVATE travex::${mod} GTest::gtest_main)
  endif()
  target_include_directories(test_${mod} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${mod} PRIVATE
    TRAVEX_SHARED_DATA="${TRAVEX_SHARED_DATA}"
    TRAVEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TRAVEX_EXE="$<TARGET_FILE:travex>")
  gtest_discover_tests(test_${mod} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600)
endforeach()
