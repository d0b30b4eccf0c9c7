#include "easel/robot/testing/fake_ur_controller.hpp"

#include <Eigen/Geometry>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/read_until.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>
#include <chrono>
#include <deque>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>
#include <thread>

#include "easel/robot/rtde.hpp"
#include "program_sockets.hpp"
#include "urscript_interpreter.hpp"

namespace easel::robot::testing {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

namespace {

enum : int { kStopped = 1, kPlaying = 2, kPausing = 3, kPaused = 4 };
enum : int { kNormal = 1, kProtective = 3, kRobotEstop = 7 };
constexpr double kSimStep = 0.002;  // s of simulated time per integration step (e-Series: 500 Hz)
constexpr auto kTick = std::chrono::milliseconds(2);
// Statements a program may run in one step without blocking before it fails, as a controller's
// "runtime too much behind".
constexpr int kStatementBudget = 100000;

using urscript::BuiltinError;
using urscript::Value;

Eigen::Matrix3d rotation_of(const Eigen::Vector3d& rv) {
  const double angle = rv.norm();
  if (angle < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, rv / angle).toRotationMatrix();
}

// URScript pose_trans: p_from_to expressed in the frame p_from (position t1 + R1·t2, rotation
// R1·R2, rotations as axis·angle vectors).
std::vector<double> pose_trans(const std::vector<double>& from,
                               const std::vector<double>& from_to) {
  const Eigen::Vector3d t1(from[0], from[1], from[2]), r1(from[3], from[4], from[5]);
  const Eigen::Vector3d t2(from_to[0], from_to[1], from_to[2]);
  const Eigen::Vector3d r2(from_to[3], from_to[4], from_to[5]);
  const Eigen::Matrix3d rot1 = rotation_of(r1);
  const Eigen::Vector3d t = t1 + rot1 * t2;
  Eigen::Vector3d r = r1;  // a pure translation keeps the rotation vector as it was
  if (r2.norm() >= 1e-12) {
    const Eigen::AngleAxisd aa(rot1 * rotation_of(r2));
    r = aa.axis() * aa.angle();
  }
  return {t.x(), t.y(), t.z(), r.x(), r.y(), r.z()};
}

}  // namespace

struct FakeUrController::Impl : urscript::Host {
  struct Session : std::enable_shared_from_this<Session> {
    enum class Kind { dashboard, secondary, rtde, silent };
    Session(Impl& i, tcp::socket s, Kind k) : impl(i), sock(std::move(s)), kind(k) {}
    Impl& impl;
    tcp::socket sock;
    Kind kind;
    std::deque<std::vector<std::uint8_t>> out;
    bool writing = false;
    bool closed = false;
    std::string text;                 // dashboard line buffer / secondary script buffer
    std::vector<std::uint8_t> bytes;  // RTDE input buffer
    std::array<std::uint8_t, 4096> chunk{};
    // RTDE
    std::optional<rtde::OutputRecipe> recipe;
    std::optional<rtde::OutputRecipe> input_recipe;
    double frequency_hz = 125.0;
    bool streaming = false;
    double last_frame_sim = -1e9;
    Clock::time_point last_frame_real{};
    // Dashboard: a session opened in local mode keeps refusing after a switch to remote.
    bool opened_in_remote = true;

    void send(std::vector<std::uint8_t> data) {
      if (closed || impl.silent || out.size() > 4000) return;
      // A controller drops an RTDE client that stops reading: here, once its socket buffers are
      // full and ~1.6 s of packages (at 125 Hz) wait behind them.
      if (kind == Kind::rtde && streaming && out.size() > 200) {
        ++impl.rtde_dropped;
        close();
        return;
      }
      out.push_back(std::move(data));
      if (!writing) write_next();
    }
    void send_text(const std::string& s) { send(std::vector<std::uint8_t>(s.begin(), s.end())); }
    void write_next() {
      writing = true;
      auto self = shared_from_this();
      asio::async_write(sock, asio::buffer(out.front()),
                        [self](const boost::system::error_code& ec, std::size_t) {
                          std::lock_guard lock(self->impl.m);
                          if (!self->out.empty()) self->out.pop_front();
                          if (ec || self->closed) {
                            self->close();
                            return;
                          }
                          if (self->out.empty()) {
                            self->writing = false;
                          } else {
                            self->write_next();
                          }
                        });
    }
    void close() {
      if (closed) return;
      closed = true;
      streaming = false;
      boost::system::error_code ignored;
      sock.shutdown(tcp::socket::shutdown_both, ignored);
      sock.close(ignored);
    }
    void read_more() {
      auto self = shared_from_this();
      sock.async_read_some(asio::buffer(chunk),
                           [self](const boost::system::error_code& ec, std::size_t n) {
                             std::lock_guard lock(self->impl.m);
                             if (ec || self->closed) {
                               if (self->kind == Kind::secondary && !self->text.empty())
                                 self->impl.load_program(self->text);
                               self->text.clear();
                               self->close();
                               return;
                             }
                             self->impl.on_bytes(*self, n);
                             if (!self->closed) self->read_more();
                           });
    }
  };

  explicit Impl(FakeUrOptions o)
      : opt(o),
        dashboard_acceptor(io,
                           tcp::endpoint(asio::ip::make_address("127.0.0.1"), o.ports.dashboard)),
        secondary_acceptor(io,
                           tcp::endpoint(asio::ip::make_address("127.0.0.1"), o.ports.secondary)),
        rtde_acceptor(io, tcp::endpoint(asio::ip::make_address("127.0.0.1"), o.ports.rtde)),
        timer(io) {
    pos = opt.home_mm;
    rotvec = Eigen::Vector3d(std::numbers::pi, 0.0, 0.0);
    last_advance = Clock::now();
    accept(dashboard_acceptor, Session::Kind::dashboard);
    accept(secondary_acceptor, Session::Kind::secondary);
    accept(rtde_acceptor, Session::Kind::rtde);
    schedule_tick();
    thread = std::thread([this] { io.run(); });
  }

  ~Impl() override {
    io.stop();
    if (thread.joinable()) thread.join();
  }

  void accept(tcp::acceptor& acceptor, Session::Kind kind) {
    acceptor.async_accept([this, &acceptor, kind](const boost::system::error_code& ec,
                                                  tcp::socket s) {
      if (ec) return;  // acceptor closed: the fake is shutting down
      {
        std::lock_guard lock(m);
        if (Clock::now() < refuse_until) {
          boost::system::error_code ignored;
          s.close(ignored);
        } else {
          auto session =
              std::make_shared<Session>(*this, std::move(s), silent ? Session::Kind::silent : kind);
          sessions.push_back(session);
          session->opened_in_remote = remote_control;
          if (kind == Session::Kind::rtde) {
            ++rtde_accepted;
            // Small kernel buffers, so a client that stops reading backs up within seconds.
            boost::system::error_code ignored;
            session->sock.set_option(asio::socket_base::send_buffer_size(8192), ignored);
          }
          if (session->kind == Session::Kind::dashboard) {
            session->send_text("Connected: Universal Robots Dashboard Server\n");
          }
          session->read_more();
        }
      }
      accept(acceptor, kind);
    });
  }

  void schedule_tick() {
    timer.expires_after(kTick);
    timer.async_wait([this](const boost::system::error_code& ec) {
      if (ec) return;
      {
        std::lock_guard lock(m);
        advance_to_now();
        start_compiled_program();
        check_watchdog();
        apply_lagged_fault();
        stream_rtde();
      }
      schedule_tick();
    });
  }

  // ----- input handling (io thread, m held) -----
  void on_bytes(Session& s, std::size_t n) {
    switch (s.kind) {
      case Session::Kind::silent:
        return;
      case Session::Kind::dashboard: {
        s.text.append(reinterpret_cast<const char*>(s.chunk.data()), n);
        std::size_t nl;
        while ((nl = s.text.find('\n')) != std::string::npos) {
          std::string line = s.text.substr(0, nl);
          s.text.erase(0, nl + 1);
          if (!line.empty() && line.back() == '\r') line.pop_back();
          s.send_text(dashboard(line, s.opened_in_remote) + "\n");
          if (line == "quit") s.close();
        }
        if (s.text.size() > 4096) s.close();
        return;
      }
      case Session::Kind::secondary: {
        s.text.append(reinterpret_cast<const char*>(s.chunk.data()), n);
        const auto end = s.text.find("\nend\n");
        if (end != std::string::npos) {
          load_program(s.text.substr(0, end + 5));
          s.text.erase(0, end + 5);
        }
        return;
      }
      case Session::Kind::rtde:
        s.bytes.insert(s.bytes.end(), s.chunk.begin(),
                       s.chunk.begin() + static_cast<std::ptrdiff_t>(n));
        for (;;) {
          auto r = rtde::next_frame(s.bytes);
          if (r.status == rtde::FrameStatus::need_more) return;
          if (r.status == rtde::FrameStatus::malformed) {
            s.close();
            return;
          }
          s.bytes.erase(s.bytes.begin(), s.bytes.begin() + static_cast<std::ptrdiff_t>(r.consumed));
          on_rtde(s, r.frame);
        }
    }
  }

  void on_rtde(Session& s, const rtde::Frame& f) {
    using rtde::PackageType;
    switch (f.type) {
      case PackageType::request_protocol_version: {
        if (rtde_behaviour.garble_handshake) {
          s.send({0x00, 0x01, 0xff, 0x13, 0x37});
          return;
        }
        const auto v = rtde::parse_request_protocol_version(f);
        const bool ok =
            v.ok() && *v.value == rtde::kProtocolVersion && !rtde_behaviour.refuse_protocol_version;
        s.send(rtde::encode_accepted(PackageType::request_protocol_version, ok));
        return;
      }
      case PackageType::get_urcontrol_version:
        s.send(rtde::encode_urcontrol_version({5, 12, 0, 1}));
        return;
      case PackageType::setup_outputs: {
        const auto req = rtde::parse_setup_outputs_request(f);
        if (!req.ok()) {
          s.close();
          return;
        }
        rtde::OutputRecipe recipe;
        recipe.id = 1;
        std::vector<std::string> type_names;
        bool all_found = true;
        for (const auto& name : req.value->names) {
          const auto t = field_type(name);
          type_names.push_back(t ? rtde::to_string(*t) : "NOT_FOUND");
          all_found = all_found && t.has_value();
          if (t) recipe.types.push_back(*t);
        }
        recipe.names = req.value->names;
        if (all_found) {
          s.recipe = recipe;
          s.frequency_hz = req.value->frequency_hz > 0 ? req.value->frequency_hz : 125.0;
        }
        s.send(rtde::encode_setup_outputs_reply(1, type_names));
        return;
      }
      case PackageType::setup_inputs: {
        const auto req = rtde::parse_setup_inputs_request(f);
        if (!req.ok()) {
          s.close();
          return;
        }
        rtde::OutputRecipe recipe;
        recipe.id = 2;
        std::vector<std::string> type_names;
        for (const auto& name : *req.value) {
          const bool known = input_register_index(name) >= 0;
          type_names.push_back(known ? "INT32" : "NOT_FOUND");
          recipe.types.push_back(rtde::FieldType::int32);
        }
        recipe.names = *req.value;
        s.input_recipe = recipe;
        s.send(rtde::encode_setup_inputs_reply(2, type_names));
        return;
      }
      case PackageType::data_package: {
        if (!s.input_recipe) return;
        const auto values = rtde::parse_data_package(f, *s.input_recipe);
        if (!values.ok()) {
          s.close();
          return;
        }
        for (std::size_t i = 0; i < values.value->size(); ++i) {
          const int idx = input_register_index(s.input_recipe->names[i]);
          if (idx < 0) continue;
          input_registers[static_cast<std::size_t>(idx)] =
              static_cast<std::int32_t>((*values.value)[i][0]);
          input_updated[static_cast<std::size_t>(idx)] = Clock::now();
        }
        return;
      }
      case PackageType::start:
        s.streaming = s.recipe.has_value();
        s.send(rtde::encode_accepted(PackageType::start, s.streaming));
        return;
      case PackageType::pause:
        s.streaming = false;
        s.send(rtde::encode_accepted(PackageType::pause, true));
        return;
      default:
        return;
    }
  }

  static int input_register_index(const std::string& name) {
    const std::string reg = "input_int_register_";
    if (name.rfind(reg, 0) != 0) return -1;
    const std::string idx = name.substr(reg.size());
    if (idx.empty() || idx.size() > 2 || idx.find_first_not_of("0123456789") != std::string::npos)
      return -1;
    const int n = std::stoi(idx);
    return n < 48 ? n : -1;
  }

  static std::optional<rtde::FieldType> field_type(const std::string& name) {
    using rtde::FieldType;
    static const std::map<std::string, FieldType> known = {
        {"timestamp", FieldType::dbl},        {"actual_TCP_pose", FieldType::vector6d},
        {"actual_q", FieldType::vector6d},    {"actual_TCP_force", FieldType::vector6d},
        {"runtime_state", FieldType::uint32}, {"robot_mode", FieldType::int32},
        {"safety_mode", FieldType::int32},    {"safety_status_bits", FieldType::uint32},
    };
    if (auto it = known.find(name); it != known.end()) return it->second;
    const std::string reg = "output_int_register_";
    if (name.rfind(reg, 0) == 0) {
      const std::string idx = name.substr(reg.size());
      if (!idx.empty() && idx.size() <= 2 &&
          idx.find_first_not_of("0123456789") == std::string::npos && std::stoi(idx) < 48) {
        return FieldType::int32;
      }
    }
    return std::nullopt;
  }

  rtde::Value field_value(const std::string& name) const {
    if (name == "timestamp") return {sim_t};
    if (name == "actual_TCP_pose")
      return {pos.x() / 1000, pos.y() / 1000, pos.z() / 1000, rotvec.x(), rotvec.y(), rotvec.z()};
    if (name == "actual_q")
      return {pos.x() / 1000, pos.y() / 1000, pos.z() / 1000, rotvec.x(), rotvec.y(), rotvec.z()};
    if (name == "actual_TCP_force") return {0, 0, 0, 0, 0, 0};
    if (name == "runtime_state")
      return {static_cast<double>(lagged_runtime ? kPlaying : runtime_state)};
    if (name == "robot_mode") return {7.0};  // RUNNING
    if (name == "safety_mode") return {static_cast<double>(safety_mode)};
    if (name == "safety_status_bits") return {static_cast<double>(1u << (safety_mode - 1))};
    const int idx = std::stoi(name.substr(std::string("output_int_register_").size()));
    return {static_cast<double>(registers[static_cast<std::size_t>(idx)])};
  }

  void stream_rtde() {
    const auto now = Clock::now();
    for (auto& weak : sessions) {
      auto s = weak.lock();
      if (!s || s->closed || !s->streaming || s->kind != Session::Kind::rtde) continue;
      if (rtde_behaviour.garble_stream) {
        s->send({0x00, 0x02, 'U', 0xde, 0xad});
        continue;
      }
      if (rtde_behaviour.frame_period_ms > 0 &&
          now - s->last_frame_real < std::chrono::milliseconds(rtde_behaviour.frame_period_ms)) {
        continue;
      }
      if (rtde_behaviour.frame_period_ms == 0 &&
          sim_t - s->last_frame_sim < 1.0 / s->frequency_hz - 1e-9)
        continue;
      s->last_frame_sim = sim_t;
      s->last_frame_real = now;
      std::vector<rtde::Value> values;
      for (const auto& name : s->recipe->names)
        values.push_back(field_value(name));
      s->send(rtde::encode_data_package(*s->recipe, values));
    }
    std::erase_if(sessions, [](const std::weak_ptr<Session>& w) { return w.expired(); });
  }

  std::string dashboard(const std::string& line, bool session_remote) {
    advance_to_now();  // commands take effect at the simulated instant they arrive
    commands.push_back(line);
    if (line == "robotmode") return "Robotmode: RUNNING";
    if (line == "is in remote control") return remote_control ? "true" : "false";
    const bool controls = line == "play" || line == "pause" || line == "stop" ||
                          line == "unlock protective stop" || line.rfind("load ", 0) == 0;
    if (controls && !(remote_control && session_remote)) {
      return "Command is not allowed due to safety reasons: the robot is in local control";
    }
    if (line == "safetystatus") {
      return std::string("Safetystatus: ") + (safety_mode == kProtective   ? "PROTECTIVE_STOP"
                                              : safety_mode == kRobotEstop ? "ROBOT_EMERGENCY_STOP"
                                                                           : "NORMAL");
    }
    if (line == "play") {
      if (safety_mode != kNormal || !program_loaded) return "Failed to execute: play";
      if (runtime_state == kPaused && waiting == Waiting::socket_read &&
          wait_deadline != Clock::time_point::max()) {
        wait_deadline += Clock::now() - paused_since;  // a read's timeout stands still in a pause
      }
      if (runtime_state == kPaused || runtime_state == kPausing) {
        runtime_state = kPlaying;
        pausing = false;
      }
      return "Starting program";
    }
    if (line == "pause") {
      if (!program_loaded || runtime_state != kPlaying) return "Failed to execute: pause";
      pausing = true;
      runtime_state = kPausing;
      pause_events.push_back({sim_t, -1.0, pos, current_move});
      return "Pausing program";
    }
    if (line == "stop") {
      if (!program_loaded) return "Failed to execute: stop";
      abort_program();
      return "Stopped";
    }
    if (line == "unlock protective stop") {
      if (safety_mode == kProtective) safety_mode = kNormal;
      return "Protective stop releasing";
    }
    if (line == "quit") return "Disconnected";
    return "could not understand: '" + line + "'";
  }

  void load_program(const std::string& script) {
    advance_to_now();
    scripts.push_back(script);
    if (!remote_control) {
      last_script_error = "program refused: the robot is in local control";
      return;
    }
    if (opt.compile_ms_per_kb > 0.0) {
      // A long program compiles before it runs; a stop meanwhile does not cancel it (as on a real
      // controller, where a late start runs unsupervised unless the program guards itself).
      compiling = script;
      compiled_at =
          Clock::now() +
          std::chrono::microseconds(static_cast<long long>(
              opt.compile_ms_per_kb * 1000.0 * static_cast<double>(script.size()) / 1024.0));
      return;
    }
    start_program(script);
  }

  void start_program(const std::string& script) {
    CompiledScript compiled;
    try {
      compiled = compile_urscript(script);
    } catch (const std::invalid_argument& e) {
      last_script_error = e.what();
      return;
    }
    if (safety_mode != kNormal) {
      last_script_error = "program refused: safety system not normal";
      return;
    }
    abort_program();  // a new program replaces the running one, as on the real controller
    machine = std::make_unique<urscript::Machine>(compiled.program);
    program_id++;
    program_loaded = true;
    runtime_state = kPlaying;
  }

  void apply_lagged_fault() {
    if (lagged_safety_mode == 0 && !lagged_runtime) return;
    if (Clock::now() < lagged_until) return;
    if (lagged_safety_mode != 0) safety_mode = lagged_safety_mode;
    lagged_safety_mode = 0;
    lagged_runtime = false;
  }

  // rtde_set_watchdog: in real time, as on a controller (the keep-alives come in real time).
  void check_watchdog() {
    if (!program_loaded || watchdog_register < 0) return;
    const auto last =
        std::max(watchdog_armed_at, input_updated[static_cast<std::size_t>(watchdog_register)]);
    if (Clock::now() - last <= watchdog_period) return;
    watchdog_trip_times.push_back(sim_t);
    if (watchdog_stops) {
      abort_program();
    } else if (runtime_state == kPlaying) {
      pausing = true;
      runtime_state = kPausing;
    }
  }

  void start_compiled_program() {
    if (compiling.empty() || Clock::now() < compiled_at) return;
    const std::string script = std::move(compiling);
    compiling.clear();
    start_program(script);
  }

  void abort_program() {
    stop_motion();
    pausing = false;
    end_program();
  }

  // The program's end (its `end`, halt, an error, a stop): its watchdog, sockets and state go.
  void end_program() {
    watchdog_register = -1;  // every watchdog ends with its program
    program_loaded = false;
    runtime_state = kStopped;
    sockets.close_all();
    machine.reset();
    waiting = Waiting::none;
  }

  void stop_motion() {
    if (in_move && current_move >= 0) executed.back().completed = false;
    in_move = false;
    speed = 0.0;
  }

  // ----- simulation (io thread, m held) -----
  void advance_to_now() {
    const auto now = Clock::now();
    double dt = std::chrono::duration<double>(now - last_advance).count() * opt.time_scale;
    last_advance = now;
    while (dt > 0.0) {
      const double h = std::min(dt, kSimStep);
      step(h);
      dt -= h;
    }
  }

  void begin_move(bool linear, const Eigen::Vector3d& target_mm, const Eigen::Vector3d& target_rv,
                  double speed_mm_s, double blend_mm) {
    ExecutedMove mv;
    mv.program = program_id;
    mv.index = move_counter++;
    mv.linear = linear;
    mv.start_mm = pos;
    mv.target_mm = target_mm;
    mv.speed_mm_s = speed_mm_s;
    mv.blend_mm = blend_mm;
    executed.push_back(mv);
    current_move = mv.index;
    move_start = mv.start_mm;
    move_target = mv.target_mm;
    move_length = (move_target - move_start).norm();
    move_done = 0.0;
    move_speed = mv.speed_mm_s;
    move_rotvec = target_rv;
    in_move = true;
  }

  // One 2 ms step: the program runs until it blocks (a move it starts blocks it), then the move
  // in flight advances.
  void step(double dt) {
    sim_t += dt;
    ++step_count;
    if (!program_loaded || runtime_state == kPaused) return;
    if (!in_move) {
      if (pausing) {
        finish_pause();
        return;
      }
      run_program();
      if (!in_move) return;  // blocked on something else, or ended
    }
    fly(dt);
  }

  void run_program() {
    try {
      if (machine->run(*this, kStatementBudget) == urscript::Machine::Status::ended) end_program();
    } catch (const urscript::ScriptError& e) {
      last_script_error = e.what();
      abort_program();
    }
  }

  void fly(double dt) {
    if (pausing) {
      speed = std::max(0.0, speed - opt.pause_deceleration_mm_s2 * dt);
    } else {
      speed = move_speed;
    }
    move_done += speed * dt;
    bool completed = false;
    if (move_done >= move_length) {
      pos = move_target;
      completed = true;
    } else if (move_length > 0.0) {
      pos = move_start + (move_target - move_start) * (move_done / move_length);
    }
    const double frac = move_length > 0.0 ? std::min(1.0, move_done / move_length) : 1.0;
    path_log.push_back({sim_t, pos, program_id, current_move});
    if (completed) {
      rotvec = move_rotvec;
      executed.back().completed = true;
      in_move = false;
    }
    if (pausing && speed <= 0.0) finish_pause();
    if (fault.kind != FaultKind::none && current_move == fault.move_index && frac >= fault.fraction)
      fire();
  }

  // ----- the program's built-ins (urscript::Host; io thread, m held) -----
  std::optional<Value> call(urscript::Builtin fn, std::vector<Value>& a) override {
    using urscript::Builtin;
    switch (fn) {
      case Builtin::set_tcp:
        (void)a[0].as_pose("pose");
        (void)a[1].as_string("tcp_name");
        return Value{};
      case Builtin::rtde_set_watchdog:
        set_watchdog(a[0].as_string("variable_name"), a[1].as_number("min_frequency"),
                     a[2].as_string("action"));
        return Value{};
      case Builtin::write_output_integer_register:
        write_register(a[0], a[1]);
        return Value{};
      case Builtin::textmsg:
        message_log.push_back(urscript::to_text(a[0]) + urscript::to_text(a[1]));
        return Value{};
      case Builtin::sleep:
        if (!(a[0].as_number("t") >= 0.0)) throw BuiltinError("t must be >= 0");
        waiting = Waiting::sleep;
        wait_until = sim_t + a[0].number;
        return std::nullopt;
      case Builtin::sync:
        waiting = Waiting::sync;
        wait_step = step_count;
        return std::nullopt;
      case Builtin::stopj:
      case Builtin::stopl:
        if (!(a[0].as_number("a") > 0.0)) throw BuiltinError("a must be > 0");
        if (a.size() > 1 && a[1].type != Value::Type::none) (void)a[1].as_number("aRot");
        stop_motion();  // at once: a move blocks the program, so none of its moves is flying
        return Value{};
      case Builtin::get_actual_tcp_pose:
        return Value::of_pose(
            {pos.x() / 1000, pos.y() / 1000, pos.z() / 1000, rotvec.x(), rotvec.y(), rotvec.z()});
      case Builtin::pose_trans:
        return Value::of_pose(pose_trans(a[0].as_pose("p_from"), a[1].as_pose("p_from_to")));
      case Builtin::movel:
      case Builtin::movej:
        start_move(fn == Builtin::movel, a);
        waiting = Waiting::move;
        return std::nullopt;
      case Builtin::socket_open:
        return open_socket(a);
      case Builtin::socket_read_binary_integer:
        return read_socket(a);
      case Builtin::socket_close:
        sockets.close(a[0].as_string("socket_name"));
        return Value{};
    }
    return Value{};
  }

  // The blocked built-in's result once it has one.
  std::optional<Value> poll() override {
    switch (waiting) {
      case Waiting::move:
        if (in_move) return std::nullopt;
        break;
      case Waiting::sleep:
        if (sim_t < wait_until - 1e-9) return std::nullopt;
        break;
      case Waiting::sync:
        if (step_count <= wait_step) return std::nullopt;
        break;
      case Waiting::socket_open: {
        const auto result = sockets.connect_result(wait_socket);
        if (result == ProgramSockets::Connect::pending) return std::nullopt;
        waiting = Waiting::none;
        return Value::of_bool(result == ProgramSockets::Connect::succeeded);
      }
      case Waiting::socket_read:
        return poll_read();
      case Waiting::none:
        break;
    }
    waiting = Waiting::none;
    return Value{};
  }

  void set_watchdog(const std::string& input, double hz, const std::string& action) {
    const int idx = input_register_index(input);
    if (idx < 0) {
      throw BuiltinError("variable_name '" + input +
                         "': the fake watches input_int_register_0..47 only");
    }
    if (!(hz > 0.0)) throw BuiltinError("min_frequency must be > 0");
    if (action != "stop" && action != "pause" && action != "ignore")
      throw BuiltinError("action must be \"ignore\", \"pause\" or \"stop\", not \"" + action +
                         "\"");
    if (action == "ignore") {
      watchdog_register = -1;
      return;
    }
    watchdog_register = idx;
    watchdog_period =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / hz));
    watchdog_stops = action == "stop";
    watchdog_armed_at = Clock::now();
  }

  void write_register(const Value& address_value, const Value& value_value) {
    // e-Series: 0–23 for fieldbus and PLC, 24–47 for RTDE clients.
    const auto address = static_cast<int>(address_value.as_integer("address", 0, 47));
    const auto value = static_cast<std::int32_t>(
        value_value.as_integer("value", std::numeric_limits<std::int32_t>::min(),
                               std::numeric_limits<std::int32_t>::max()));
    registers[static_cast<std::size_t>(address)] = value;
    register_log.push_back({program_id, sim_t, value, address});
  }

  void start_move(bool linear, const std::vector<Value>& a) {
    const std::string what = linear ? "pose" : "q";
    if (a[0].type == Value::Type::list)
      throw BuiltinError(what +
                         ": joint positions are not supported by the fake, only a pose p[…]");
    const auto& p = a[0].as_pose(what);
    (void)a[1].as_number("a");
    const double v = a[2].as_number("v"), t = a[3].as_number("t"), r = a[4].as_number("r");
    if (!(t >= 0.0)) throw BuiltinError("t must be >= 0");
    if (!(r >= 0.0)) throw BuiltinError("r must be >= 0");
    const Eigen::Vector3d target(p[0] * 1000.0, p[1] * 1000.0, p[2] * 1000.0);
    double speed_mm_s = (target - pos).norm() / (t > 0.0 ? t : 1.0);
    if (t <= 0.0) {
      if (!(v > 0.0)) throw BuiltinError("v must be > 0");
      speed_mm_s = linear ? v * 1000.0 : v * opt.joint_move_mm_per_rad;
    }
    begin_move(linear, target, Eigen::Vector3d(p[3], p[4], p[5]), speed_mm_s, r * 1000.0);
  }

  std::optional<Value> open_socket(const std::vector<Value>& a) {
    const std::string& host = a[0].as_string("address");
    const auto port = static_cast<std::uint16_t>(a[1].as_integer("port", 1, 65535));
    wait_socket = a[2].as_string("socket_name");
    if (Clock::now() < refuse_until || opt.block_outgoing) {  // network down (drop_links), firewall
      sockets.close(wait_socket);
      return Value::of_bool(false);
    }
    sockets.open(wait_socket, host, port, std::chrono::seconds(2));  // the manual's 2 s
    waiting = Waiting::socket_open;
    return std::nullopt;
  }

  std::optional<Value> read_socket(const std::vector<Value>& a) {
    wait_count = static_cast<std::size_t>(a[0].as_integer("number", 1, 30));
    wait_socket = a[1].as_string("socket_name");
    const double timeout = a[2].as_number("timeout");  // real seconds; <= 0: wait for ever
    wait_deadline = timeout > 0.0 ? Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                       std::chrono::duration<double>(timeout))
                                  : Clock::time_point::max();
    waiting = Waiting::socket_read;
    return poll_read();
  }

  // [n, v1, …, vn], or [0, -1, …, -1] on a timeout or a closed socket (the manual's failure).
  std::optional<Value> poll_read() {
    std::vector<std::int32_t> ints;
    const auto r = sockets.read_ints(wait_socket, wait_count, ints);
    if (r == ProgramSockets::Read::waiting && Clock::now() < wait_deadline) return std::nullopt;
    waiting = Waiting::none;
    std::vector<double> out(wait_count + 1, -1.0);
    out[0] = 0.0;
    if (r == ProgramSockets::Read::ready) {
      out[0] = static_cast<double>(wait_count);
      for (std::size_t i = 0; i < ints.size(); ++i)
        out[i + 1] = ints[i];
    }
    return Value::of_list(std::move(out));
  }

  void finish_pause() {
    pausing = false;
    runtime_state = kPaused;
    paused_since = Clock::now();
    if (!pause_events.empty() && pause_events.back().halted_s < 0) {
      pause_events.back().halted_s = sim_t;
      pause_events.back().halted_at_mm = pos;
    }
  }

  void fire() {
    const FaultTrigger f = fault;
    fault.kind = FaultKind::none;
    faults_fired++;
    // A real controller keeps running its program when the PC's links go away.
    if (f.kind != FaultKind::drop_links) abort_program();
    switch (f.kind) {
      case FaultKind::drop_links:
        for (auto& w : sessions) {
          if (auto s = w.lock()) s->close();
        }
        sockets.close_all();  // the program's own links go too; it reads [0] from them next
        refuse_until = Clock::now() + std::chrono::milliseconds(f.outage_ms);
        break;
      case FaultKind::protective_stop:
      case FaultKind::emergency_stop: {
        const int mode = f.kind == FaultKind::protective_stop ? kProtective : kRobotEstop;
        if (f.field_lag_ms <= 0) {
          safety_mode = mode;
        } else if (f.runtime_first) {
          lagged_safety_mode = mode;  // the program already stopped above
          lagged_until = Clock::now() + std::chrono::milliseconds(f.field_lag_ms);
        } else {
          safety_mode = mode;  // the arm halted above; RTDE reports the program's end later
          lagged_runtime = true;
          lagged_until = Clock::now() + std::chrono::milliseconds(f.field_lag_ms);
        }
        break;
      }
      case FaultKind::none:
        break;
    }
  }

  FakeUrOptions opt;
  asio::io_context io;
  tcp::acceptor dashboard_acceptor, secondary_acceptor, rtde_acceptor;
  asio::steady_timer timer;
  std::thread thread;
  mutable std::mutex m;

  FaultTrigger fault;
  RtdeBehaviour rtde_behaviour;
  bool silent = false;
  bool remote_control = true;
  int rtde_dropped = 0;
  int rtde_accepted = 0;
  int lagged_safety_mode = 0;   ///< a safety mode that reaches RTDE at lagged_until
  bool lagged_runtime = false;  ///< RTDE reports the halted program as playing until lagged_until
  Clock::time_point lagged_until{};
  std::string compiling;  ///< a program being compiled, started at compiled_at
  Clock::time_point compiled_at{};
  Clock::time_point refuse_until{};
  int faults_fired = 0;

  double sim_t = 0.0;
  Clock::time_point last_advance;
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotvec = Eigen::Vector3d::Zero();
  int runtime_state = kStopped;
  int safety_mode = kNormal;
  std::array<std::int32_t, 48> registers{};
  std::array<std::int32_t, 48> input_registers{};
  std::array<Clock::time_point, 48> input_updated{};
  int watchdog_register = -1;  ///< the armed watchdog's input register, −1 for none
  Clock::duration watchdog_period{};
  bool watchdog_stops = true;
  Clock::time_point watchdog_armed_at{};
  std::vector<double> watchdog_trip_times;

  // The running program and what it waits for.
  enum class Waiting { none, move, sleep, sync, socket_open, socket_read };
  std::unique_ptr<urscript::Machine> machine;
  ProgramSockets sockets{io, m};
  Waiting waiting = Waiting::none;
  double wait_until = 0.0;  ///< sleep: simulated
  long long step_count = 0;
  long long wait_step = 0;  ///< sync: the step it was called in
  std::string wait_socket;
  std::size_t wait_count = 0;         ///< socket read: integers
  Clock::time_point wait_deadline{};  ///< socket read: real time
  Clock::time_point paused_since{};
  std::vector<std::string> message_log;
  int program_id = 0;
  bool program_loaded = false;
  bool in_move = false;
  bool pausing = false;
  double speed = 0.0;
  Eigen::Vector3d move_start = Eigen::Vector3d::Zero(), move_target = Eigen::Vector3d::Zero();
  Eigen::Vector3d move_rotvec = Eigen::Vector3d::Zero();
  double move_length = 0.0, move_done = 0.0, move_speed = 0.0;
  int move_counter = 0;
  int current_move = -1;

  std::vector<PathSample> path_log;
  std::vector<ExecutedMove> executed;
  std::vector<RegisterWrite> register_log;
  std::vector<PauseEvent> pause_events;
  std::vector<std::string> commands;
  std::vector<std::string> scripts;
  std::string last_script_error;
  std::vector<std::weak_ptr<Session>> sessions;
};

FakeUrController::FakeUrController(FakeUrOptions options)
    : impl_(std::make_unique<Impl>(options)) {}
FakeUrController::~FakeUrController() = default;

UrPorts FakeUrController::ports() const {
  return {impl_->dashboard_acceptor.local_endpoint().port(),
          impl_->secondary_acceptor.local_endpoint().port(),
          impl_->rtde_acceptor.local_endpoint().port()};
}

void FakeUrController::set_fault(const FaultTrigger& fault) {
  std::lock_guard lock(impl_->m);
  impl_->fault = fault;
}

void FakeUrController::drop_links(std::chrono::milliseconds outage) {
  // On the io thread: the sessions' sockets are only touched there.
  asio::post(impl_->io, [impl = impl_.get(), outage] {
    std::lock_guard lock(impl->m);
    impl->fault = {FaultKind::drop_links, 0, 0.0, static_cast<int>(outage.count())};
    impl->fire();
  });
}

void FakeUrController::set_rtde_behaviour(const RtdeBehaviour& behaviour) {
  std::lock_guard lock(impl_->m);
  impl_->rtde_behaviour = behaviour;
}

void FakeUrController::set_remote_control(bool remote) {
  std::lock_guard lock(impl_->m);
  impl_->remote_control = remote;
}

bool FakeUrController::program_running() const {
  std::lock_guard lock(impl_->m);
  return impl_->program_loaded || !impl_->compiling.empty();
}

std::int32_t FakeUrController::input_register(int n) const {
  std::lock_guard lock(impl_->m);
  return n >= 0 && n < 48 ? impl_->input_registers[static_cast<std::size_t>(n)] : 0;
}

void FakeUrController::set_silent(bool silent) {
  std::lock_guard lock(impl_->m);
  impl_->silent = silent;
}

void FakeUrController::set_tool_pose(const Eigen::Vector3d& position_mm,
                                     const Eigen::Vector3d& rotation_vector) {
  std::lock_guard lock(impl_->m);
  impl_->pos = position_mm;
  impl_->rotvec = rotation_vector;
}

double FakeUrController::sim_time() const {
  std::lock_guard lock(impl_->m);
  return impl_->sim_t + std::chrono::duration<double>(Clock::now() - impl_->last_advance).count() *
                            impl_->opt.time_scale;
}

#define EASEL_FAKE_GETTER(type, name, member) \
  type FakeUrController::name() const {       \
    std::lock_guard lock(impl_->m);           \
    return impl_->member;                     \
  }
EASEL_FAKE_GETTER(std::vector<PathSample>, path, path_log)
EASEL_FAKE_GETTER(std::vector<ExecutedMove>, moves, executed)
EASEL_FAKE_GETTER(std::vector<RegisterWrite>, register_writes, register_log)
EASEL_FAKE_GETTER(std::vector<PauseEvent>, pauses, pause_events)
EASEL_FAKE_GETTER(std::vector<std::string>, dashboard_commands, commands)
EASEL_FAKE_GETTER(std::vector<std::string>, programs, scripts)
EASEL_FAKE_GETTER(int, fault_count, faults_fired)
EASEL_FAKE_GETTER(std::vector<double>, watchdog_trips, watchdog_trip_times)
EASEL_FAKE_GETTER(int, rtde_clients_dropped, rtde_dropped)
EASEL_FAKE_GETTER(int, rtde_connections, rtde_accepted)
EASEL_FAKE_GETTER(std::string, last_script_error, last_script_error)
EASEL_FAKE_GETTER(std::vector<std::string>, messages, message_log)
#undef EASEL_FAKE_GETTER

std::size_t FakeUrController::max_unread_motion_bytes() const {
  std::lock_guard lock(impl_->m);
  return impl_->sockets.max_unread_bytes();
}

}  // namespace easel::robot::testing
