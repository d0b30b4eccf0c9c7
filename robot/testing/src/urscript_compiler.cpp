// The URScript tokenizer and one-pass compiler of the fake controller (urscript_interpreter.hpp):
// one statement per line, expressions compiled straight to stack-machine ops.

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "urscript_interpreter.hpp"

namespace easel::robot::testing {

namespace urscript {
namespace {

constexpr std::size_t kNone = static_cast<std::size_t>(-1);

struct Token {
  enum class Kind { name, number, string, symbol, end };
  Kind kind = Kind::end;
  std::string text;
  double number = 0.0;
};

bool is_digit(char c) {
  return std::isdigit(static_cast<unsigned char>(c)) != 0;
}
bool is_name_start(char c) {
  return std::isalpha(static_cast<unsigned char>(c)) != 0 || c == '_';
}
bool is_name_char(char c) {
  return is_name_start(c) || is_digit(c);
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

[[noreturn]] void bad(int line, const std::string& text, const std::string& why) {
  throw std::invalid_argument("URScript line " + std::to_string(line) + " '" + text + "': " + why);
}

// Words that are not variable names: the statements and operators of the subset, and URScript's
// other statements (rejected as unsupported).
const std::set<std::string>& keywords() {
  static const std::set<std::string> words = {
      "def",    "end",    "if",   "elif", "else",     "while",          "break",        "halt",
      "local",  "global", "not",  "and",  "or",       "True",           "False",        "return",
      "thread", "run",    "join", "kill", "continue", "enter_critical", "exit_critical"};
  return words;
}

class Tokenizer {
 public:
  Tokenizer(const std::string& text, int line) : s_(text), line_(line) {}
  std::vector<Token> run();

 private:
  Token number();
  Token name();
  Token string();
  Token symbol();
  [[noreturn]] void fail(const std::string& why) const { bad(line_, s_, why); }

  const std::string& s_;
  int line_;
  std::size_t i_ = 0;
};

std::vector<Token> Tokenizer::run() {
  std::vector<Token> out;
  while (i_ < s_.size()) {
    const char c = s_[i_];
    if (c == ' ' || c == '\t' || c == '\r') {
      ++i_;
    } else if (c == '#') {
      break;  // a comment runs to the end of the line, also after code
    } else if (is_digit(c) || (c == '.' && i_ + 1 < s_.size() && is_digit(s_[i_ + 1]))) {
      out.push_back(number());
    } else if (is_name_start(c)) {
      out.push_back(name());
    } else if (c == '"') {
      out.push_back(string());
    } else {
      out.push_back(symbol());
    }
  }
  out.emplace_back();  // Kind::end
  return out;
}

Token Tokenizer::number() {
  const std::size_t begin = i_;
  const auto digits = [this] {
    while (i_ < s_.size() && is_digit(s_[i_]))
      ++i_;
  };
  digits();
  if (i_ < s_.size() && s_[i_] == '.') {
    ++i_;
    digits();
  }
  if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
    std::size_t j = i_ + 1;
    if (j < s_.size() && (s_[j] == '+' || s_[j] == '-')) ++j;
    if (j < s_.size() && is_digit(s_[j])) {
      i_ = j;
      digits();
    }
  }
  if (i_ < s_.size() && (is_name_char(s_[i_]) || s_[i_] == '.')) fail("malformed number");
  Token t;
  t.kind = Token::Kind::number;
  t.text = s_.substr(begin, i_ - begin);
  t.number = std::strtod(t.text.c_str(), nullptr);
  return t;
}

Token Tokenizer::name() {
  const std::size_t begin = i_;
  while (i_ < s_.size() && is_name_char(s_[i_]))
    ++i_;
  Token t;
  t.kind = Token::Kind::name;
  t.text = s_.substr(begin, i_ - begin);
  return t;
}

Token Tokenizer::string() {
  const auto close = s_.find('"', i_ + 1);
  if (close == std::string::npos) fail("unterminated string");
  Token t;
  t.kind = Token::Kind::string;
  t.text = s_.substr(i_ + 1, close - i_ - 1);
  i_ = close + 1;
  return t;
}

Token Tokenizer::symbol() {
  Token t;
  t.kind = Token::Kind::symbol;
  const std::string two = s_.substr(i_, 2);
  if (two == "==" || two == "!=" || two == "<=" || two == ">=") {
    t.text = two;
  } else if (std::string("()[],:=<>+-*/").find(s_[i_]) != std::string::npos) {
    t.text = std::string(1, s_[i_]);
  } else {
    fail(std::string("unexpected character '") + s_[i_] + "'");
  }
  i_ += t.text.size();
  return t;
}

struct Block {
  enum class Kind { def, branch, loop };
  Kind kind = Kind::def;
  int line = 0;
  std::string text;
  std::size_t pending = kNone;     ///< branch: the jump_if_false to the next branch; loop: exit
  std::vector<std::size_t> exits;  ///< branch: jumps to its end; loop: breaks
  std::size_t loop_start = 0;
  bool has_else = false;
};

class Compiler {
 public:
  CompiledScript compile(const std::string& script);

 private:
  void line(int number, const std::string& text);
  void statement();
  void def_statement();
  void end_statement();
  void if_statement();
  void elif_statement();
  void else_statement();
  void while_statement();
  void break_statement();
  void halt_statement() { emit(op(OpCode::halt)); }
  void assignment();
  void expression_statement();

  void expression();
  void and_expr();
  void not_expr();
  void equality();
  void comparison();
  void additive();
  void term();
  void unary();
  void postfix();
  void primary();
  void name_expr(const std::string& name);
  void call(const std::string& name);
  int sequence(const std::string& close);
  void binary(BinaryOp b);

  [[nodiscard]] const Token& peek(std::size_t ahead = 0) const {
    return tokens_[std::min(pos_ + ahead, tokens_.size() - 1)];
  }
  bool accept(const std::string& symbol);
  bool accept_word(const std::string& word);
  void expect(const std::string& symbol);
  std::string expect_name();
  Block& branch_block(const char* statement);
  [[nodiscard]] Block block(Block::Kind kind) const {
    Block b;
    b.kind = kind;
    b.line = line_;
    b.text = text_;
    return b;
  }

  std::size_t emit(Op o);
  [[nodiscard]] static Op op(OpCode code) {
    Op o;
    o.code = code;
    return o;
  }
  void patch(std::size_t at) { ops_[at].target = ops_.size(); }
  int slot(const std::string& name);
  [[noreturn]] void fail(const std::string& why) const { bad(line_, text_, why); }

  std::vector<Op> ops_;
  std::vector<std::string> calls_;
  std::vector<std::string> variables_;
  std::vector<bool> assigned_;
  std::vector<std::pair<int, std::string>> first_read_;  ///< per slot: the line that reads it
  std::vector<Block> blocks_;
  std::vector<std::string> lines_;
  std::string name_;
  bool started_ = false;
  bool ended_ = false;
  std::vector<Token> tokens_;
  std::size_t pos_ = 0;
  int line_ = 0;
  std::string text_;
  bool statement_start_ = false;
};

CompiledScript Compiler::compile(const std::string& script) {
  lines_.emplace_back();
  int number = 0;
  for (std::size_t start = 0; start < script.size();) {
    auto nl = script.find('\n', start);
    if (nl == std::string::npos) nl = script.size();
    lines_.push_back(trim(script.substr(start, nl - start)));
    line(++number, lines_.back());
    start = nl + 1;
  }
  if (!started_)
    throw std::invalid_argument("URScript: no program (expected 'def name():' … 'end')");
  if (!blocks_.empty())
    bad(blocks_.back().line, blocks_.back().text, "block not closed: missing 'end'");
  for (std::size_t s = 0; s < variables_.size(); ++s) {
    if (!assigned_[s]) {
      bad(first_read_[s].first, first_read_[s].second,
          "variable '" + variables_[s] + "' is never assigned");
    }
  }
  auto program = std::make_shared<CompiledProgram>();
  program->ops = std::move(ops_);
  program->variables = variables_;
  program->lines = lines_;
  CompiledScript out;
  out.line_count = number;
  out.name = name_;
  out.calls = calls_;
  out.program = std::move(program);
  return out;
}

void Compiler::line(int number, const std::string& text) {
  line_ = number;
  text_ = text;
  tokens_ = Tokenizer(text, number).run();
  pos_ = 0;
  if (peek().kind == Token::Kind::end) return;  // blank, or a comment
  statement_start_ = true;
  statement();
  if (peek().kind != Token::Kind::end) fail("unexpected '" + peek().text + "'");
}

void Compiler::statement() {
  using Handler = void (Compiler::*)();
  static const std::map<std::string, Handler> handlers = {
      {"def", &Compiler::def_statement},     {"end", &Compiler::end_statement},
      {"if", &Compiler::if_statement},       {"elif", &Compiler::elif_statement},
      {"else", &Compiler::else_statement},   {"while", &Compiler::while_statement},
      {"break", &Compiler::break_statement}, {"halt", &Compiler::halt_statement}};
  const Token& t = peek();
  if (t.kind == Token::Kind::name && t.text == "def") {
    ++pos_;
    def_statement();
    return;
  }
  if (!started_) fail("a program must start with 'def name():'");
  if (ended_) fail("statement after the program's end");
  if (t.kind == Token::Kind::name) {
    if (const auto it = handlers.find(t.text); it != handlers.end()) {
      ++pos_;
      (this->*it->second)();
      return;
    }
    if (t.text == "local" || t.text == "global") {
      ++pos_;
      assignment();
      return;
    }
    if (keywords().contains(t.text) && t.text != "not" && t.text != "True" && t.text != "False")
      fail("'" + t.text + "' is not supported by the fake controller");
    if (peek(1).kind == Token::Kind::symbol && peek(1).text == "=") {
      assignment();
      return;
    }
  }
  expression_statement();
}

void Compiler::def_statement() {
  if (started_) fail("one 'def' per program: a second or nested 'def' is not supported");
  name_ = expect_name();
  expect("(");
  expect(")");
  expect(":");
  started_ = true;
  blocks_.push_back(block(Block::Kind::def));
}

void Compiler::end_statement() {
  if (blocks_.empty()) fail("'end' without a block");
  statement_start_ = false;
  Block b = std::move(blocks_.back());
  blocks_.pop_back();
  if (b.kind == Block::Kind::def) {
    emit(op(OpCode::end));
    ended_ = true;
    return;
  }
  if (b.kind == Block::Kind::loop) {
    Op back = op(OpCode::jump);
    back.target = b.loop_start;
    emit(back);
  }
  if (b.pending != kNone) patch(b.pending);
  for (const auto at : b.exits)
    patch(at);
}

void Compiler::if_statement() {
  expression();
  Block b = block(Block::Kind::branch);
  b.pending = emit(op(OpCode::jump_if_false));
  expect(":");
  blocks_.push_back(std::move(b));
}

Block& Compiler::branch_block(const char* statement) {
  if (blocks_.empty() || blocks_.back().kind != Block::Kind::branch || blocks_.back().has_else)
    fail(std::string("'") + statement + "' without an open 'if'");
  return blocks_.back();
}

void Compiler::elif_statement() {
  Block& b = branch_block("elif");
  statement_start_ = false;
  b.exits.push_back(emit(op(OpCode::jump)));  // the branch before ends here
  patch(b.pending);
  statement_start_ = true;
  expression();
  b.pending = emit(op(OpCode::jump_if_false));
  expect(":");
}

void Compiler::else_statement() {
  Block& b = branch_block("else");
  statement_start_ = false;
  b.exits.push_back(emit(op(OpCode::jump)));
  patch(b.pending);
  b.pending = kNone;
  b.has_else = true;
  expect(":");
}

void Compiler::while_statement() {
  Block b = block(Block::Kind::loop);
  b.loop_start = ops_.size();
  expression();
  b.pending = emit(op(OpCode::jump_if_false));
  expect(":");
  blocks_.push_back(std::move(b));
}

void Compiler::break_statement() {
  for (auto it = blocks_.rbegin(); it != blocks_.rend(); ++it) {
    if (it->kind == Block::Kind::loop) {
      it->exits.push_back(emit(op(OpCode::jump)));
      return;
    }
  }
  fail("'break' outside a loop");
}

void Compiler::assignment() {
  const std::string name = expect_name();
  if (peek().kind == Token::Kind::symbol && peek().text == "[")
    fail("assignment to an element is not supported by the fake controller");
  expect("=");
  expression();
  Op store = op(OpCode::store);
  store.arg = slot(name);
  assigned_[static_cast<std::size_t>(store.arg)] = true;
  emit(store);
}

void Compiler::expression_statement() {
  const std::size_t before = ops_.size();
  expression();
  if (ops_.size() == before || ops_.back().code != OpCode::call)
    fail("a statement must be a call, an assignment or a control statement");
  emit(op(OpCode::pop));
}

// ----- expressions, lowest precedence first: or, and, not, == !=, < > <= >=, + -, * /, unary -,
// indexing, atoms.

void Compiler::expression() {
  and_expr();
  while (accept_word("or")) {
    and_expr();
    binary(BinaryOp::logical_or);
  }
}

void Compiler::and_expr() {
  not_expr();
  while (accept_word("and")) {
    not_expr();
    binary(BinaryOp::logical_and);
  }
}

void Compiler::not_expr() {
  if (accept_word("not")) {
    not_expr();
    emit(op(OpCode::logical_not));
    return;
  }
  equality();
}

void Compiler::equality() {
  comparison();
  for (;;) {
    if (accept("==")) {
      comparison();
      binary(BinaryOp::eq);
    } else if (accept("!=")) {
      comparison();
      binary(BinaryOp::ne);
    } else {
      return;
    }
  }
}

void Compiler::comparison() {
  static const std::map<std::string, BinaryOp> ops = {
      {"<", BinaryOp::lt}, {">", BinaryOp::gt}, {"<=", BinaryOp::le}, {">=", BinaryOp::ge}};
  additive();
  while (peek().kind == Token::Kind::symbol && ops.contains(peek().text)) {
    const BinaryOp b = ops.at(peek().text);
    ++pos_;
    additive();
    binary(b);
  }
}

void Compiler::additive() {
  term();
  for (;;) {
    if (accept("+")) {
      term();
      binary(BinaryOp::add);
    } else if (accept("-")) {
      term();
      binary(BinaryOp::sub);
    } else {
      return;
    }
  }
}

void Compiler::term() {
  unary();
  for (;;) {
    if (accept("*")) {
      unary();
      binary(BinaryOp::mul);
    } else if (accept("/")) {
      unary();
      binary(BinaryOp::div);
    } else {
      return;
    }
  }
}

void Compiler::unary() {
  if (accept("-")) {
    unary();
    emit(op(OpCode::negate));
    return;
  }
  postfix();
}

void Compiler::postfix() {
  primary();
  while (accept("[")) {
    expression();
    expect("]");
    emit(op(OpCode::index));
  }
}

void Compiler::primary() {
  const Token t = peek();
  if (t.kind == Token::Kind::number || t.kind == Token::Kind::string) {
    ++pos_;
    Op push = op(OpCode::push);
    push.constant =
        t.kind == Token::Kind::number ? Value::of_number(t.number) : Value::of_string(t.text);
    emit(push);
  } else if (t.kind == Token::Kind::name) {
    ++pos_;
    name_expr(t.text);
  } else if (accept("(")) {
    expression();
    expect(")");
  } else if (accept("[")) {
    Op make = op(OpCode::make_list);
    make.arg = sequence("]");
    emit(make);
  } else {
    fail(t.kind == Token::Kind::end ? std::string("expression expected at the end of the line")
                                    : "expression expected at '" + t.text + "'");
  }
}

void Compiler::name_expr(const std::string& name) {
  if (name == "True" || name == "False") {
    Op push = op(OpCode::push);
    push.constant = Value::of_bool(name == "True");
    emit(push);
  } else if (name == "p" && accept("[")) {
    Op make = op(OpCode::make_pose);
    make.arg = sequence("]");
    if (make.arg != 6) fail("a pose p[…] has 6 elements, not " + std::to_string(make.arg));
    emit(make);
  } else if (accept("(")) {
    call(name);
  } else if (keywords().contains(name)) {
    fail("unexpected '" + name + "'");
  } else {
    Op load = op(OpCode::load);
    load.arg = slot(name);
    auto& first = first_read_[static_cast<std::size_t>(load.arg)];
    if (first.first == 0) first = {line_, text_};
    emit(load);
  }
}

void Compiler::call(const std::string& name) {
  const auto& specs = builtins();
  const auto it = std::find_if(specs.begin(), specs.end(),
                               [&](const BuiltinSpec& s) { return s.name == name; });
  if (it == specs.end()) fail("unknown function '" + name + "'");
  calls_.push_back(name);  // before the arguments' calls: source order
  const BuiltinSpec& spec = *it;
  std::vector<int> params;
  bool keyword_seen = false;
  if (!accept(")")) {
    do {
      int param = static_cast<int>(params.size());
      if (peek().kind == Token::Kind::name && peek(1).kind == Token::Kind::symbol &&
          peek(1).text == "=") {
        const std::string key = peek().text;
        pos_ += 2;
        const auto p = std::find_if(spec.params.begin(), spec.params.end(),
                                    [&](const Param& q) { return q.name == key; });
        if (p == spec.params.end()) fail(name + "() has no parameter '" + key + "'");
        param = static_cast<int>(p - spec.params.begin());
        keyword_seen = true;
      } else if (keyword_seen) {
        fail("a positional argument after a keyword argument");
      } else if (param >= static_cast<int>(spec.params.size())) {
        fail("too many arguments to " + name + "()");
      }
      if (std::find(params.begin(), params.end(), param) != params.end())
        fail(name + "(): argument '" + spec.params[static_cast<std::size_t>(param)].name +
             "' given twice");
      expression();
      params.push_back(param);
    } while (accept(","));
    expect(")");
  }
  for (std::size_t i = 0; i < spec.params.size(); ++i) {
    if (!spec.params[i].default_value &&
        std::find(params.begin(), params.end(), static_cast<int>(i)) == params.end())
      fail(name + "() needs argument '" + spec.params[i].name + "'");
  }
  Op c = op(OpCode::call);
  c.arg = static_cast<int>(it - specs.begin());
  c.arg_params = std::move(params);
  emit(c);
}

int Compiler::sequence(const std::string& close) {
  int n = 0;
  if (accept(close)) return 0;
  do {
    expression();
    ++n;
  } while (accept(","));
  expect(close);
  return n;
}

void Compiler::binary(BinaryOp b) {
  Op o = op(OpCode::binary);
  o.binary = b;
  emit(o);
}

bool Compiler::accept(const std::string& symbol) {
  if (peek().kind != Token::Kind::symbol || peek().text != symbol) return false;
  ++pos_;
  return true;
}

bool Compiler::accept_word(const std::string& word) {
  if (peek().kind != Token::Kind::name || peek().text != word) return false;
  ++pos_;
  return true;
}

void Compiler::expect(const std::string& symbol) {
  if (accept(symbol)) return;
  fail("expected '" + symbol + "'" +
       (peek().kind == Token::Kind::end ? std::string(" at the end of the line")
                                        : " before '" + peek().text + "'"));
}

std::string Compiler::expect_name() {
  const Token& t = peek();
  if (t.kind != Token::Kind::name) fail("a name expected");
  if (keywords().contains(t.text)) fail("'" + t.text + "' is a keyword, not a name");
  ++pos_;
  return t.text;
}

std::size_t Compiler::emit(Op o) {
  o.line = line_;
  o.statement = statement_start_;
  statement_start_ = false;
  ops_.push_back(std::move(o));
  return ops_.size() - 1;
}

int Compiler::slot(const std::string& name) {
  const auto it = std::find(variables_.begin(), variables_.end(), name);
  if (it != variables_.end()) return static_cast<int>(it - variables_.begin());
  variables_.push_back(name);
  assigned_.push_back(false);
  first_read_.emplace_back(0, std::string());
  return static_cast<int>(variables_.size() - 1);
}

}  // namespace
}  // namespace urscript

CompiledScript compile_urscript(const std::string& script) {
  return urscript::Compiler().compile(script);
}

}  // namespace easel::robot::testing
