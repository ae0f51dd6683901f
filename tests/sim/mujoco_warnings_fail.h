// Include first (before catch.hpp) in a test file that runs MuJoCo: any MuJoCo warning during a test case fails it, as in
// MuJoCo's own test fixture (STYLE.md). A test that provokes warnings on purpose holds a
// sim::MujocoMessageGuard, which takes the hook while it lives and gives it back afterwards.
#pragma once

#define CATCH_CONFIG_EXTERNAL_INTERFACES  // Catch2 v2: listeners
#include <catch2/catch.hpp>
#include <mujoco/mujoco.h>

namespace aplnav::test {

struct MujocoWarningsFailTests : Catch::TestEventListenerBase {
  using TestEventListenerBase::TestEventListenerBase;
  static void on_warning(const char* message) { FAIL_CHECK("MuJoCo warning: " << message); }
  void testCaseStarting(const Catch::TestCaseInfo&) override { mju_user_warning = on_warning; }
  void testCaseEnded(const Catch::TestCaseStats&) override { mju_user_warning = nullptr; }
};
CATCH_REGISTER_LISTENER(MujocoWarningsFailTests)

}  // namespace aplnav::test
