#pragma once
// The UR driver's links, shared by its source files (ur_driver.cpp, ur_driver_stop.cpp).

#include "easel/robot/ur_driver.hpp"
#include "ur_links.hpp"

namespace easel::robot {

struct UrDriver::Links {
  detail::DashboardLink dashboard;
  detail::RtdeLink rtde;
  bool connected = false;
};

}  // namespace easel::robot
