#include "easel/core/folder_lock.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <string>

#include "easel/testing/test_support.hpp"

namespace {

using easel::core::FolderBusy;
using easel::core::FolderLock;

TEST(FolderLock, ASecondHolderIsRefusedWithTheFirstOnesDescription) {
  const easel::testing::ScratchDir dir;
  const auto file = dir.path() / "easel.lock";
  auto first = FolderLock::acquire(file, "easel serve pid 11");
  EXPECT_EQ(FolderLock::read_holder(file), "easel serve pid 11");
  first.describe("easel serve pid 11 port 8080");
  try {
    (void)FolderLock::acquire(file, "easel serve pid 12");
    FAIL() << "a second lock on the same file was granted";
  } catch (const FolderBusy& e) {
    EXPECT_EQ(e.holder(), "easel serve pid 11 port 8080");
    const std::string what = e.what();
    EXPECT_NE(what.find(dir.path().string()), std::string::npos) << what;
    EXPECT_NE(what.find("pid 11 port 8080"), std::string::npos) << what;
  }
  // The refused attempt did not overwrite the holder's text.
  EXPECT_EQ(FolderLock::read_holder(file), "easel serve pid 11 port 8080");
}

TEST(FolderLock, ReleasingTheLockLetsTheNextHolderIn) {
  const easel::testing::ScratchDir dir;
  const auto file = dir.path() / "easel.lock";
  { const auto first = FolderLock::acquire(file, "first"); }
  const auto second = FolderLock::acquire(file, "second");
  EXPECT_EQ(FolderLock::read_holder(file), "second");
  // A moved lock still holds.
  auto moved = FolderLock::acquire(dir.path() / "other.lock", "moved");
  FolderLock target = std::move(moved);
  EXPECT_THROW((void)FolderLock::acquire(dir.path() / "other.lock", "x"), FolderBusy);
}

TEST(FolderLock, AnotherProcessIsRefusedAndGetsTheLockOnceTheHolderIsGone) {
  const easel::testing::ScratchDir dir;
  const auto file = dir.path() / "easel.lock";
  const auto try_in_child = [&file] {
    const pid_t pid = ::fork();
    if (pid == 0) {
      try {
        const auto lock = FolderLock::acquire(file, "child");
        ::_exit(0);
      } catch (const FolderBusy&) {
        ::_exit(3);
      } catch (...) {
        ::_exit(4);
      }
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  {
    const auto held = FolderLock::acquire(file, "parent");
    EXPECT_EQ(try_in_child(), 3);
  }
  EXPECT_EQ(try_in_child(), 0);
}

TEST(FolderLock, AFolderThatCannotHoldTheFileIsASystemError) {
  const easel::testing::ScratchDir dir;
  EXPECT_THROW((void)FolderLock::acquire(dir.path() / "missing" / "easel.lock", "x"),
               std::system_error);
  EXPECT_EQ(FolderLock::read_holder(dir.path() / "missing" / "easel.lock"), "");
}

}  // namespace
