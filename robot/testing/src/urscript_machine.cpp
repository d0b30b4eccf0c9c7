// The fake controller's URScript values, built-in table and stack machine
// (urscript_interpreter.hpp).

#include <charconv>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "urscript_interpreter.hpp"

namespace easel::robot::testing::urscript {

namespace {

std::string number_text(double v) {
  if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 1e15)
    return std::to_string(static_cast<long long>(v));
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : std::string("nan");
}

// Appends rather than `"literal" + std::string&&`, which trips GCC 12's -Wrestrict (a false
// positive).
std::string items_text(const char* prefix, const std::vector<double>& items) {
  std::string s = prefix;
  s += '[';
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) s += ", ";
    s += number_text(items[i]);
  }
  s += ']';
  return s;
}

const char* symbol_of(BinaryOp b) {
  switch (b) {
    case BinaryOp::mul:
      return "*";
    case BinaryOp::div:
      return "/";
    case BinaryOp::add:
      return "+";
    case BinaryOp::sub:
      return "-";
    case BinaryOp::lt:
      return "<";
    case BinaryOp::gt:
      return ">";
    case BinaryOp::le:
      return "<=";
    case BinaryOp::ge:
      return ">=";
    case BinaryOp::eq:
      return "==";
    case BinaryOp::ne:
      return "!=";
    case BinaryOp::logical_and:
      return "and";
    case BinaryOp::logical_or:
      return "or";
  }
  return "?";
}

}  // namespace

Value Value::of_number(double v) {
  Value x;
  x.type = Type::number;
  x.number = v;
  return x;
}

Value Value::of_bool(bool v) {
  Value x;
  x.type = Type::boolean;
  x.boolean = v;
  return x;
}

Value Value::of_string(std::string v) {
  Value x;
  x.type = Type::string;
  x.text = std::move(v);
  return x;
}

Value Value::of_list(std::vector<double> v) {
  Value x;
  x.type = Type::list;
  x.items = std::move(v);
  return x;
}

Value Value::of_pose(std::vector<double> v) {
  Value x;
  x.type = Type::pose;
  x.items = std::move(v);
  return x;
}

double Value::as_number(const std::string& what) const {
  if (type != Type::number) throw BuiltinError(what + " must be a number, not " + type_name(type));
  return number;
}

std::int64_t Value::as_integer(const std::string& what, std::int64_t lo, std::int64_t hi) const {
  const double v = as_number(what);
  if (v != std::floor(v) || v < static_cast<double>(lo) || v > static_cast<double>(hi)) {
    throw BuiltinError(what + " must be an integer in " + std::to_string(lo) + ".." +
                       std::to_string(hi) + ", not " + number_text(v));
  }
  return static_cast<std::int64_t>(v);
}

bool Value::as_bool(const std::string& what) const {
  if (type != Type::boolean)
    throw BuiltinError(what + " must be a boolean, not " + type_name(type));
  return boolean;
}

const std::string& Value::as_string(const std::string& what) const {
  if (type != Type::string) throw BuiltinError(what + " must be a string, not " + type_name(type));
  return text;
}

const std::vector<double>& Value::as_pose(const std::string& what) const {
  if (type != Type::pose) throw BuiltinError(what + " must be a pose p[…], not " + type_name(type));
  return items;
}

const char* type_name(Value::Type type) {
  switch (type) {
    case Value::Type::none:
      return "nothing (a call without a result)";
    case Value::Type::number:
      return "a number";
    case Value::Type::boolean:
      return "a boolean";
    case Value::Type::string:
      return "a string";
    case Value::Type::list:
      return "a list";
    case Value::Type::pose:
      return "a pose";
  }
  return "?";
}

std::string to_text(const Value& value) {
  switch (value.type) {
    case Value::Type::none:
      return "None";
    case Value::Type::number:
      return number_text(value.number);
    case Value::Type::boolean:
      return value.boolean ? "True" : "False";
    case Value::Type::string:
      return value.text;
    case Value::Type::list:
      return items_text("", value.items);
    case Value::Type::pose:
      return items_text("p", value.items);
  }
  return "?";
}

const std::vector<BuiltinSpec>& builtins() {
  const auto num = [](double v) { return std::optional<Value>(Value::of_number(v)); };
  const auto str = [](const char* s) { return std::optional<Value>(Value::of_string(s)); };
  const std::optional<Value> required;
  const std::optional<Value> nothing = Value{};
  static const std::vector<BuiltinSpec> specs = {
      {"set_tcp", Builtin::set_tcp, {{"pose", required}, {"tcp_name", str("")}}},
      {"rtde_set_watchdog",
       Builtin::rtde_set_watchdog,
       {{"variable_name", required}, {"min_frequency", required}, {"action", str("pause")}}},
      {"write_output_integer_register",
       Builtin::write_output_integer_register,
       {{"address", required}, {"value", required}}},
      {"textmsg", Builtin::textmsg, {{"s1", required}, {"s2", str("")}}},
      {"sleep", Builtin::sleep, {{"t", required}}},
      {"sync", Builtin::sync, {}},
      {"stopj", Builtin::stopj, {{"a", required}}},
      {"stopl", Builtin::stopl, {{"a", required}, {"aRot", nothing}}},
      {"get_actual_tcp_pose", Builtin::get_actual_tcp_pose, {}},
      {"pose_trans", Builtin::pose_trans, {{"p_from", required}, {"p_from_to", required}}},
      {"movel",
       Builtin::movel,
       {{"pose", required}, {"a", num(1.2)}, {"v", num(0.25)}, {"t", num(0)}, {"r", num(0)}}},
      {"movej",
       Builtin::movej,
       {{"q", required}, {"a", num(1.4)}, {"v", num(1.05)}, {"t", num(0)}, {"r", num(0)}}},
      {"socket_open",
       Builtin::socket_open,
       {{"address", required}, {"port", required}, {"socket_name", str("socket_0")}}},
      {"socket_read_binary_integer",
       Builtin::socket_read_binary_integer,
       {{"number", required}, {"socket_name", str("socket_0")}, {"timeout", num(2)}}},
      {"socket_close", Builtin::socket_close, {{"socket_name", str("socket_0")}}},
  };
  return specs;
}

// ----- the machine

Machine::Machine(std::shared_ptr<const CompiledProgram> program)
    : program_(std::move(program)), variables_(program_->variables.size()) {}

Machine::Status Machine::run(Host& host, int statement_budget) {
  const auto& ops = program_->ops;
  if (waiting_ && !ended_) {
    const Op& op = ops[pc_];
    std::optional<Value> result;
    try {
      result = host.poll();
    } catch (const BuiltinError& e) {
      fail(op, builtins()[static_cast<std::size_t>(op.arg)].name + "(): " + e.what());
    }
    if (!result) return Status::blocked;
    waiting_ = false;
    stack_.push_back(std::move(*result));
    ++pc_;
  }
  int statements = 0;
  while (!ended_ && !waiting_ && pc_ < ops.size()) {
    const Op& op = ops[pc_];
    if (op.statement && ++statements > statement_budget) {
      fail(op, "runtime too much behind: more than " + std::to_string(statement_budget) +
                   " statements in one 2 ms step without a blocking call");
    }
    exec(op, host);
  }
  if (waiting_) return Status::blocked;
  ended_ = true;
  return Status::ended;
}

void Machine::exec(const Op& op, Host& host) {
  switch (op.code) {
    case OpCode::push:
      stack_.push_back(op.constant);
      break;
    case OpCode::load: {
      const auto& v = variables_[static_cast<std::size_t>(op.arg)];
      if (!v) {
        fail(op, "variable '" + program_->variables[static_cast<std::size_t>(op.arg)] +
                     "' is used before it is assigned");
      }
      stack_.push_back(*v);
      break;
    }
    case OpCode::store:
      variables_[static_cast<std::size_t>(op.arg)] = pop();
      break;
    case OpCode::make_list:
    case OpCode::make_pose:
      exec_make(op);
      break;
    case OpCode::index:
      exec_index(op);
      break;
    case OpCode::call:
      exec_call(op, host);
      return;  // advances pc_ itself, or leaves it on the blocked call
    case OpCode::negate: {
      const Value v = pop();
      if (v.type != Value::Type::number)
        fail(op, std::string("unary '-' needs a number, not ") + type_name(v.type));
      stack_.push_back(Value::of_number(-v.number));
      break;
    }
    case OpCode::logical_not: {
      const Value v = pop();
      if (v.type != Value::Type::boolean)
        fail(op, std::string("'not' needs a boolean, not ") + type_name(v.type));
      stack_.push_back(Value::of_bool(!v.boolean));
      break;
    }
    case OpCode::binary:
      exec_binary(op);
      break;
    case OpCode::jump:
      pc_ = op.target;
      return;
    case OpCode::jump_if_false: {
      const Value c = pop();
      if (c.type != Value::Type::boolean)
        fail(op, std::string("a condition must be a boolean, not ") + type_name(c.type));
      pc_ = c.boolean ? pc_ + 1 : op.target;
      return;
    }
    case OpCode::pop:
      (void)pop();
      break;
    case OpCode::halt:
    case OpCode::end:
      ended_ = true;
      return;
  }
  ++pc_;
}

void Machine::exec_call(const Op& op, Host& host) {
  const BuiltinSpec& spec = builtins()[static_cast<std::size_t>(op.arg)];
  std::vector<Value> args(spec.params.size());
  std::vector<bool> given(spec.params.size(), false);
  for (std::size_t i = op.arg_params.size(); i-- > 0;) {
    const auto p = static_cast<std::size_t>(op.arg_params[i]);
    args[p] = pop();
    given[p] = true;
  }
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (!given[i]) args[i] = *spec.params[i].default_value;  // the compiler checked it has one
  }
  std::optional<Value> result;
  try {
    result = host.call(spec.fn, args);
  } catch (const BuiltinError& e) {
    fail(op, spec.name + "(): " + e.what());
  }
  if (!result) {
    waiting_ = true;
    return;
  }
  stack_.push_back(std::move(*result));
  ++pc_;
}

void Machine::exec_binary(const Op& op) {
  const Value b = pop();
  const Value a = pop();
  const BinaryOp k = op.binary;
  const std::string sym = symbol_of(k);
  if (k == BinaryOp::eq || k == BinaryOp::ne) {
    if (a.type != b.type)
      fail(op, "'" + sym + "' compares " + type_name(a.type) + " with " + type_name(b.type));
    const bool same =
        a.number == b.number && a.boolean == b.boolean && a.text == b.text && a.items == b.items;
    stack_.push_back(Value::of_bool(k == BinaryOp::eq ? same : !same));
    return;
  }
  if (k == BinaryOp::logical_and || k == BinaryOp::logical_or) {
    if (a.type != Value::Type::boolean || b.type != Value::Type::boolean)
      fail(op,
           "'" + sym + "' needs booleans, not " + type_name(a.type) + " and " + type_name(b.type));
    stack_.push_back(Value::of_bool(k == BinaryOp::logical_and ? a.boolean && b.boolean
                                                               : a.boolean || b.boolean));
    return;
  }
  if (a.type != Value::Type::number || b.type != Value::Type::number)
    fail(op, "'" + sym + "' needs numbers, not " + type_name(a.type) + " and " + type_name(b.type));
  const double x = a.number, y = b.number;
  switch (k) {
    case BinaryOp::mul:
      stack_.push_back(Value::of_number(x * y));
      return;
    case BinaryOp::div:
      if (y == 0.0) fail(op, "division by zero");
      stack_.push_back(Value::of_number(x / y));
      return;
    case BinaryOp::add:
      stack_.push_back(Value::of_number(x + y));
      return;
    case BinaryOp::sub:
      stack_.push_back(Value::of_number(x - y));
      return;
    case BinaryOp::lt:
      stack_.push_back(Value::of_bool(x < y));
      return;
    case BinaryOp::gt:
      stack_.push_back(Value::of_bool(x > y));
      return;
    case BinaryOp::le:
      stack_.push_back(Value::of_bool(x <= y));
      return;
    default:
      stack_.push_back(Value::of_bool(x >= y));
      return;
  }
}

void Machine::exec_index(const Op& op) {
  const Value i = pop();
  const Value c = pop();
  if (c.type != Value::Type::list && c.type != Value::Type::pose)
    fail(op, std::string("cannot index ") + type_name(c.type));
  if (i.type != Value::Type::number || i.number != std::floor(i.number))
    fail(op, "an index must be an integer, not " + to_text(i));
  if (i.number < 0 || i.number >= static_cast<double>(c.items.size())) {
    fail(op, "index " + to_text(i) + " out of range for " + type_name(c.type) + " of " +
                 std::to_string(c.items.size()));
  }
  stack_.push_back(Value::of_number(c.items[static_cast<std::size_t>(i.number)]));
}

void Machine::exec_make(const Op& op) {
  const bool pose = op.code == OpCode::make_pose;
  std::vector<double> items(static_cast<std::size_t>(op.arg));
  for (std::size_t k = items.size(); k-- > 0;) {
    const Value v = pop();
    if (v.type != Value::Type::number)
      fail(op,
           std::string(pose ? "a pose" : "a list") + " holds numbers, not " + type_name(v.type));
    items[k] = v.number;
  }
  stack_.push_back(pose ? Value::of_pose(std::move(items)) : Value::of_list(std::move(items)));
}

Value Machine::pop() {
  if (stack_.empty()) throw ScriptError("URScript: internal error: the value stack is empty");
  Value v = std::move(stack_.back());
  stack_.pop_back();
  return v;
}

void Machine::fail(const Op& op, const std::string& why) const {
  const auto& lines = program_->lines;
  const auto n = static_cast<std::size_t>(op.line);
  throw ScriptError("URScript line " + std::to_string(op.line) + " '" +
                    (n < lines.size() ? lines[n] : std::string()) + "': " + why);
}

}  // namespace easel::robot::testing::urscript
