#pragma once
// Starts a real server on 127.0.0.1 with an ephemeral port and a scratch data directory.

#include <gtest/gtest.h>

#include <memory>

#include "easel/server/server.hpp"
#include "easel/testing/test_support.hpp"
#include "test_client.hpp"
#include "test_stages.hpp"

namespace easel::server::testing {

class ServerTest : public ::testing::Test {
 protected:
  ServerOptions options() {
    ServerOptions o;
    o.port = 0;
    o.data_dir = scratch_.path() / "data";
    o.stages = test_stages(control_);
    o.websocket.idle_timeout = std::chrono::seconds(10);
    return o;
  }
  void start(ServerOptions o) {
    server_ = std::make_unique<Server>(std::move(o));
    server_->start();
    port_ = server_->port();
  }
  void start() { start(options()); }
  void stop() {
    if (server_) server_->stop();
    server_.reset();
  }
  void TearDown() override {
    control_->gate_open = true;
    stop();
  }

  easel::testing::ScratchDir scratch_{"easel-server-test"};
  std::shared_ptr<StageControl> control_ = std::make_shared<StageControl>();
  std::unique_ptr<Server> server_;
  std::uint16_t port_ = 0;
};

}  // namespace easel::server::testing
