# Arm drivers: the robot::ArmDriver interface, canvas/brush calibration and the Universal Robots driver
# (URScript on the secondary interface, RTDE for state, Dashboard server for play/pause/stop).
easel_add_module(robot DEPENDS easel::planning Eigen3::Eigen Boost::headers Threads::Threads)
# The resident control program ships as robot/resources/easel_control.script; the driver sends that
# file's text, compiled in (a change to it reconfigures).
set(robot_control_script "${CMAKE_CURRENT_SOURCE_DIR}/resources/easel_control.script")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${robot_control_script}")
file(READ "${robot_control_script}" EASEL_CONTROL_SCRIPT)
configure_file(resources/control_program_text.cpp.in
               "${CMAKE_CURRENT_BINARY_DIR}/generated/control_program_text.cpp" @ONLY)
target_sources(easel_robot PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/generated/control_program_text.cpp")
# Asio 1.74's scheduler trips GCC 12's -Wnull-dereference once inlined at -O3 (a false positive inside
# Boost). Only the files that instantiate Asio get the exemption.
set(robot_asio_sources "${CMAKE_CURRENT_SOURCE_DIR}/src/timed_socket.cpp"
                       "${CMAKE_CURRENT_SOURCE_DIR}/src/motion_link.cpp")
set_source_files_properties(${robot_asio_sources} PROPERTIES COMPILE_OPTIONS
                            "-Wno-null-dereference;${EASEL_ASIO_TSAN_OPTIONS}")

if(EASEL_BUILD_TESTS)
  # A fake UR controller that speaks the three protocols on loopback. Tests only: not part of easel::robot.
  file(GLOB_RECURSE robot_testing_srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/testing/src/*.cpp")
  if(NOT robot_testing_srcs)
    return()
  endif()
  add_library(easel_robot_testing STATIC ${robot_testing_srcs})
  set_source_files_properties(${robot_testing_srcs} PROPERTIES COMPILE_OPTIONS
                              "-Wno-null-dereference;${EASEL_ASIO_TSAN_OPTIONS}")
  target_include_directories(easel_robot_testing PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/testing/include")
  target_link_libraries(easel_robot_testing PUBLIC easel::robot PRIVATE easel_warnings easel_sanitizers)
  # The fake as a process for the server-level fault test (tests/fault: arm-link). Not installed.
  add_executable(easel_fake_ur "${CMAKE_CURRENT_SOURCE_DIR}/testing/tools/fake_ur_main.cpp")
  set_target_properties(easel_fake_ur PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
  target_link_libraries(easel_fake_ur PRIVATE easel_robot_testing nlohmann_json::nlohmann_json
                                              easel_warnings easel_sanitizers)
  # The fake GRBL as a process, for `easel run/serve --arm grbl+tcp://…` against it (docs/robot.md).
  add_executable(easel_fake_grbl "${CMAKE_CURRENT_SOURCE_DIR}/testing/tools/fake_grbl_main.cpp")
  set_target_properties(easel_fake_grbl PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
  target_link_libraries(easel_fake_grbl PRIVATE easel_robot_testing nlohmann_json::nlohmann_json
                                                easel_warnings easel_sanitizers)
  foreach(t easel_robot_unit_tests easel_robot_integration_tests)
    if(TARGET ${t})
      target_link_libraries(${t} PRIVATE easel_robot_testing)
    endif()
  endforeach()
endif()
