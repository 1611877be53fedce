# The studio's tests: QTest-driven GoogleTest cases in one executable with its own main (it makes
# the QApplication). They need a display: scripts/test.sh runs them under xvfb-run; without one
# each test skips with a message. Screenshots go to <build>/test-artifacts/.
file(GLOB app_test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(tl_app_tests ${app_test_srcs})
target_link_libraries(tl_app_tests PRIVATE tl_testsupport tl_app Qt6::Test GTest::gtest)
# Every mode, linked whole as in the program, so the studio's tests open every mode's demo.
foreach(mode tl_mix tl_shutter tl_motionblur tl_lightpaint tl_retime)
  get_target_property(type ${mode} TYPE)
  if(type STREQUAL "STATIC_LIBRARY")
    target_link_libraries(tl_app_tests PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,${mode}>")
  endif()
endforeach()
target_include_directories(tl_app_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_precompile_headers(tl_app_tests REUSE_FROM tl_app)
set_target_properties(tl_app_tests PROPERTIES AUTOMOC ON)
gtest_discover_tests(tl_app_tests PROPERTIES LABELS app DISCOVERY_TIMEOUT 60 TIMEOUT 300
                     WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
