#pragma once
// robot/resources/easel_control.script as text, generated into the build tree by
// robot/CMakeLists.txt so the program the driver sends is the file the repository ships.

namespace easel::robot::detail {
extern const char* const kControlProgramTemplate;
}
