#pragma once
// The UR driver's links, shared by its source files (ur_driver.cpp, ur_driver_stop.cpp).

#include "easel/robot/ur_driver.hpp"
#include "motion_link.hpp"
#include "ur_links.hpp"

namespace easel::robot {

struct UrDriver::Links {
  detail::DashboardLink dashboard;
  detail::RtdeLink rtde;
  detail::MotionLink motion;       ///< the control program connects back here for its messages
  std::string controller_address;  ///< the arm's address, the only peer the motion link takes
  std::string driver_address;      ///< ours, as the arm sees it (the program connects to it)
  bool connected = false;
};

}  // namespace easel::robot
