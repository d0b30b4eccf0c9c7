# The simulated studio (and SimArm, its robot::ArmDriver): robot models from URDF, kinematics and IK, Bullet multibody physics, paint deposit.
easel_add_module(sim
  DEPENDS easel::robot easel::planning Eigen3::Eigen ${OpenCV_LIBS}
  PRIVATE_DEPENDS PkgConfig::BULLET PkgConfig::URDFDOM assimp::assimp nlohmann_json::nlohmann_json
                  ${CMAKE_DL_LIBS})
# The renderer needs only the EGL and GL headers (libegl-dev, libgl-dev): libEGL is opened at run
# time, so a machine without GL still builds and runs everything else.
target_include_directories(easel_sim PRIVATE ${OPENGL_INCLUDE_DIR} ${OPENGL_EGL_INCLUDE_DIRS})

# The checked-in studio must be exactly what the generator writes.
if(EASEL_BUILD_TESTS)
  add_test(NAME unit.sim.studio_assets_up_to_date
           COMMAND sh -c "rm -rf \"$1\" && \"$0\" --out \"$1\" >/dev/null && diff -r -x README.md \"$1\" \"$2\""
                   $<TARGET_FILE:easel_make_studio_assets> ${CMAKE_CURRENT_BINARY_DIR}/studio_assets_check
                   ${PROJECT_SOURCE_DIR}/assets/studio)
  set_tests_properties(unit.sim.studio_assets_up_to_date PROPERTIES LABELS unit)
endif()

# The Khronos glTF validator (tools/gltf-validate, `npm ci` by scripts/install-deps) must reject a
# broken file, or the recorder tests' "zero errors" would prove nothing. Skipped when not installed.
if(EASEL_BUILD_TESTS)
  add_test(NAME unit.sim.gltf_validator_rejects_broken_files
           COMMAND ${PROJECT_SOURCE_DIR}/tools/gltf-validate/self-test.sh)
  set_tests_properties(unit.sim.gltf_validator_rejects_broken_files
                       PROPERTIES LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()
# robot_model.cpp checks the URDF joint graph with TinyXML (urdfdom's own XML parser, not in its
# pkg-config libraries) before urdfdom links anything; see check_joint_graph.
target_link_libraries(easel_sim PRIVATE tinyxml)
