#pragma once
// The fake controller's URScript interpreter: a tokenizer and a one-pass parser that compile the
// subset in fake_ur_controller.hpp into a flat list of stack-machine ops (push, load, store, call,
// jump, jump-if-false, …), and the Machine that runs those ops a 2 ms step at a time. Built-ins are
// the Host's (the controller): the Machine binds their arguments and hands them over; a built-in
// that blocks (a move, sleep, a socket read) returns nothing and the Machine polls the Host at each
// later step until it has the result, with the program counter and value stack left as they were.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "easel/robot/testing/fake_ur_controller.hpp"

namespace easel::robot::testing {

namespace urscript {

struct Value {
  enum class Type { none, number, boolean, string, list, pose };
  Type type = Type::none;
  double number = 0.0;
  bool boolean = false;
  std::string text;
  std::vector<double> items;  ///< list or pose (6: m, axis·angle)

  static Value of_number(double v);
  static Value of_bool(bool v);
  static Value of_string(std::string v);
  static Value of_list(std::vector<double> v);
  static Value of_pose(std::vector<double> v);

  // Argument checks for built-ins: throw BuiltinError naming `what`.
  [[nodiscard]] double as_number(const std::string& what) const;
  [[nodiscard]] std::int64_t as_integer(const std::string& what, std::int64_t lo,
                                        std::int64_t hi) const;
  [[nodiscard]] bool as_bool(const std::string& what) const;
  [[nodiscard]] const std::string& as_string(const std::string& what) const;
  [[nodiscard]] const std::vector<double>& as_pose(const std::string& what) const;
};

[[nodiscard]] const char* type_name(Value::Type type);
/// As textmsg shows it: 3, 0.25, True, "text" without quotes, [1, 2], p[0.1, 0, …].
[[nodiscard]] std::string to_text(const Value& value);

/// A runtime error of the program: the controller stops it (message "URScript line N '…': why").
struct ScriptError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
/// Thrown by a built-in about its arguments; the Machine adds the line.
struct BuiltinError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class Builtin {
  set_tcp,
  rtde_set_watchdog,
  write_output_integer_register,
  textmsg,
  sleep,
  sync,
  stopj,
  stopl,
  get_actual_tcp_pose,
  pose_trans,
  movel,
  movej,
  socket_open,
  socket_read_binary_integer,
  socket_close,
};

struct Param {
  std::string name;
  std::optional<Value> default_value;  ///< nullopt: required
};

struct BuiltinSpec {
  std::string name;
  Builtin fn;
  std::vector<Param> params;
};

/// The built-ins the fake knows, with the URScript manual's parameter names and defaults.
[[nodiscard]] const std::vector<BuiltinSpec>& builtins();

class Host {
 public:
  virtual ~Host() = default;
  /// Runs a built-in; `args` in parameter order, defaults filled in. nullopt: it blocks, and
  /// poll() is asked at each later step until it returns the result. Throws BuiltinError.
  virtual std::optional<Value> call(Builtin fn, std::vector<Value>& args) = 0;
  virtual std::optional<Value> poll() = 0;
};

enum class OpCode {
  push,
  load,
  store,
  make_list,
  make_pose,
  index,
  call,
  negate,
  logical_not,
  binary,
  jump,
  jump_if_false,
  pop,
  halt,
  end
};
enum class BinaryOp { mul, div, add, sub, lt, gt, le, ge, eq, ne, logical_and, logical_or };

struct Op {
  OpCode code = OpCode::end;
  int line = 0;
  bool statement = false;  ///< the first op of a statement (counted against the step budget)
  Value constant;          ///< push
  int arg = 0;  ///< load/store: variable slot; make_list/make_pose: count; call: builtins() index
  BinaryOp binary = BinaryOp::add;
  std::size_t target = 0;       ///< jump, jump_if_false
  std::vector<int> arg_params;  ///< call: the parameter each pushed argument fills, in order
};

class Machine {
 public:
  enum class Status { blocked, ended };
  explicit Machine(std::shared_ptr<const CompiledProgram> program);
  /// Runs until a built-in blocks or the program ends (its `end`, or `halt`). Throws ScriptError on
  /// a runtime error, also once more than `statement_budget` statements ran without blocking.
  Status run(Host& host, int statement_budget);

 private:
  void exec(const Op& op, Host& host);
  void exec_call(const Op& op, Host& host);
  void exec_binary(const Op& op);
  void exec_index(const Op& op);
  void exec_make(const Op& op);
  Value pop();
  [[noreturn]] void fail(const Op& op, const std::string& why) const;

  std::shared_ptr<const CompiledProgram> program_;
  std::vector<Value> stack_;
  std::vector<std::optional<Value>> variables_;
  std::size_t pc_ = 0;
  bool waiting_ = false;  ///< the op at pc_ is a call that blocked
  bool ended_ = false;
};

}  // namespace urscript

struct CompiledProgram {
  std::vector<urscript::Op> ops;
  std::vector<std::string> variables;  ///< by slot
  std::vector<std::string> lines;      ///< source lines, trimmed, [0] unused
};

}  // namespace easel::robot::testing
