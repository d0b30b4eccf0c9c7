# The simulated studio: robot models from URDF, kinematics and IK, Bullet multibody physics, paint deposit.
easel_add_module(sim
  DEPENDS easel::planning Eigen3::Eigen ${OpenCV_LIBS}
  PRIVATE_DEPENDS PkgConfig::BULLET PkgConfig::URDFDOM assimp::assimp nlohmann_json::nlohmann_json)
