// A libFuzzer-free driver for the fuzz targets, so the ordinary GCC builds (release, asan-ubsan)
// can run them as CTest tests (label fuzz-smoke) without a second compiler build:
//
//   <name>_fuzz_replay <corpus-dir> [--mutations N] [--seed S] [--max-len BYTES]
//                      [--artifact-prefix PATH] [--only K]
//
// Every file of the corpus directory is fed once to LLVMFuzzerTestOneInput, then N mutants of them.
// Mutants come from a seeded splitmix64 stream and a fixed list of byte edits, so a given
// (corpus, N, seed) is the same sequence of inputs on every machine and every run: the smoke test
// is bounded by count, never by time, and a failure replays with `--only K`. There is no coverage
// feedback; finding new paths is the clang/libFuzzer build's job (scripts/run-fuzzers).
//
// A failing input (trap, sanitizer abort, escaped exception, crash) is written to
// <artifact-prefix>crash-<K> by a signal handler before the process dies.
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/common_interface_defs.h>
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

using Bytes = std::vector<std::uint8_t>;

// splitmix64: tiny, and its output is fixed by the algorithm (std:: distributions are not).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30U)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27U)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31U);
  }
  /// Uniform enough in [0, n) for mutation choices; n > 0.
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(next() % n); }

 private:
  std::uint64_t state_;
};

// Tokens that parsers of numbers, lengths and text formats tend to mishandle.
constexpr std::array<std::string_view, 20> kTokens = {"0",          "-1",
                                                      "4294967296", "9223372036854775808",
                                                      "1e300",      "-1e300",
                                                      "NaN",        "\"",
                                                      "\\",         "{",
                                                      "}",          "[",
                                                      "]",          ":",
                                                      "\r\n",       "%00",
                                                      "\xff\xfe",   "\x00\x00\x00\x00",
                                                      "<",          "&#0;"};
constexpr std::array<std::uint8_t, 8> kBytes = {0x00, 0x01, 0x7f, 0x80, 0xff, '\n', ' ', '9'};

// One byte edit of `b` (possibly using `other`, another corpus input, for splicing).
void mutate_once(Bytes& b, const Bytes& other, Rng& rng, std::size_t max_len) {
  const std::size_t op = rng.below(11);
  const auto pos = [&](std::size_t extra) { return rng.below(b.size() + extra); };
  switch (op) {
    case 0:  // flip a bit
      if (!b.empty()) b[pos(0)] ^= static_cast<std::uint8_t>(1U << rng.below(8));
      break;
    case 1:  // overwrite a byte with a random one
      if (!b.empty()) b[pos(0)] = static_cast<std::uint8_t>(rng.next());
      break;
    case 2:  // overwrite a byte with an edge value
      if (!b.empty()) b[pos(0)] = kBytes[rng.below(kBytes.size())];
      break;
    case 3: {  // insert a few random bytes
      const std::size_t n = 1 + rng.below(4);
      const std::size_t at = pos(1);
      for (std::size_t i = 0; i < n; ++i) {
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(at),
                 static_cast<std::uint8_t>(rng.next()));
      }
      break;
    }
    case 4: {  // erase a range
      if (b.empty()) break;
      const std::size_t at = pos(0);
      const std::size_t n = 1 + rng.below(std::min<std::size_t>(b.size() - at, 16));
      b.erase(b.begin() + static_cast<std::ptrdiff_t>(at),
              b.begin() + static_cast<std::ptrdiff_t>(at + n));
      break;
    }
    case 5: {  // duplicate a range somewhere else (repeated fields, nested brackets)
      if (b.empty()) break;
      const std::size_t at = pos(0);
      const std::size_t n = 1 + rng.below(std::min<std::size_t>(b.size() - at, 64));
      const Bytes piece(b.begin() + static_cast<std::ptrdiff_t>(at),
                        b.begin() + static_cast<std::ptrdiff_t>(at + n));
      const std::size_t to = pos(1);
      b.insert(b.begin() + static_cast<std::ptrdiff_t>(to), piece.begin(), piece.end());
      break;
    }
    case 6: {  // insert a token
      const std::string_view t = kTokens[rng.below(kTokens.size())];
      const std::size_t at = pos(1);
      b.insert(b.begin() + static_cast<std::ptrdiff_t>(at), t.begin(), t.end());
      break;
    }
    case 7: {  // replace a run of digits (or any byte) by a token: sizes, counts, indices
      if (b.empty()) break;
      std::size_t at = pos(0);
      std::size_t end = at;
      while (end < b.size() && b[end] >= '0' && b[end] <= '9')
        ++end;
      if (end == at) end = at + 1;
      const std::string_view t = kTokens[rng.below(5)];
      b.erase(b.begin() + static_cast<std::ptrdiff_t>(at),
              b.begin() + static_cast<std::ptrdiff_t>(end));
      b.insert(b.begin() + static_cast<std::ptrdiff_t>(at), t.begin(), t.end());
      break;
    }
    case 8: {  // splice: our head, the other input's tail
      if (other.empty()) break;
      b.resize(pos(1));
      const std::size_t from = rng.below(other.size());
      b.insert(b.end(), other.begin() + static_cast<std::ptrdiff_t>(from), other.end());
      break;
    }
    case 9: {  // nest: wrap a range in up to thousands of brackets (recursion depth, stack use)
      const std::size_t depth = std::size_t{1} << rng.below(15);
      const std::size_t from = pos(1);
      const std::size_t to = from + rng.below(b.size() - from + 1);
      const bool object = rng.below(2) == 0;
      const std::string_view open = object ? std::string_view("{\"a\":") : std::string_view("[");
      const char close = object ? '}' : ']';
      b.insert(b.begin() + static_cast<std::ptrdiff_t>(to), depth,
               static_cast<std::uint8_t>(close));
      Bytes opens;
      for (std::size_t i = 0; i < depth && opens.size() < max_len; ++i)
        opens.insert(opens.end(), open.begin(), open.end());
      b.insert(b.begin() + static_cast<std::ptrdiff_t>(from), opens.begin(), opens.end());
      break;
    }
    default:  // truncate
      b.resize(pos(1));
      break;
  }
  if (b.size() > max_len) b.resize(max_len);
}

// What the crash handler writes: the input being run and where to put it.
const std::uint8_t* g_current = nullptr;
std::size_t g_current_size = 0;
std::string g_crash_path;  // set before each mutant so the handler only calls write(2)
std::string g_crash_note;

// Only async-signal-safe calls: it runs from a signal handler or ASan's death callback.
void write_current_input() {
  if (g_current != nullptr && !g_crash_path.empty()) {
    const int fd = ::open(g_crash_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      std::size_t done = 0;
      while (done < g_current_size) {
        const ssize_t n = ::write(fd, g_current + done, g_current_size - done);
        if (n <= 0) break;
        done += static_cast<std::size_t>(n);
      }
      ::close(fd);
      (void)!::write(STDERR_FILENO, g_crash_note.data(), g_crash_note.size());
    }
    g_current = nullptr;
  }
}

extern "C" void on_fatal_signal(int sig) {
  write_current_input();
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

struct Options {
  std::filesystem::path corpus;
  std::uint64_t mutations = 0;
  std::uint64_t seed = 1;
  std::size_t max_len = 65536;  // libFuzzer's -max_len in scripts/run-fuzzers
  std::string artifact_prefix = "./";
  std::optional<std::uint64_t> only;  // run just this input number (0-based over files+mutants)
};

std::uint64_t parse_number(const std::string& flag, const char* text) {
  if (text == nullptr) throw std::invalid_argument(flag + ": missing value");
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(text, &end, 10);
  if (errno != 0 || end == text || *end != '\0' || text[0] == '-') {
    throw std::invalid_argument(flag + ": '" + text + "' is not a non-negative integer");
  }
  return v;
}

Options parse_args(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const char* value = i + 1 < argc ? argv[i + 1] : nullptr;
    if (a == "--mutations") {
      o.mutations = parse_number(a, value), ++i;
    } else if (a == "--seed") {
      o.seed = parse_number(a, value), ++i;
    } else if (a == "--max-len") {
      o.max_len = static_cast<std::size_t>(parse_number(a, value)), ++i;
    } else if (a == "--only") {
      o.only = parse_number(a, value), ++i;
    } else if (a == "--artifact-prefix") {
      if (value == nullptr) throw std::invalid_argument(a + ": missing value");
      o.artifact_prefix = value, ++i;
    } else if (!a.empty() && a[0] == '-') {
      throw std::invalid_argument("unknown option '" + a + "'");
    } else if (o.corpus.empty()) {
      o.corpus = a;
    } else {
      throw std::invalid_argument("one corpus directory only (got '" + a + "' too)");
    }
  }
  if (o.corpus.empty()) throw std::invalid_argument("no corpus directory given");
  if (!std::filesystem::is_directory(o.corpus)) {
    throw std::invalid_argument("corpus '" + o.corpus.string() + "' is not a directory");
  }
  if (o.max_len == 0) throw std::invalid_argument("--max-len: must be at least 1");
  return o;
}

struct Input {
  std::string name;
  Bytes bytes;
};

std::vector<Input> read_corpus(const std::filesystem::path& dir) {
  std::vector<Input> inputs;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    Input input{entry.path().filename().string(),
                Bytes(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>())};
    inputs.push_back(std::move(input));
  }
  // Directory order is the file system's; sorting makes the mutant sequence reproducible.
  std::sort(inputs.begin(), inputs.end(),
            [](const Input& a, const Input& b) { return a.name < b.name; });
  if (inputs.empty()) throw std::invalid_argument("corpus '" + dir.string() + "' has no files");
  return inputs;
}

// Runs one input; remembers it for the crash handler. Returns its wall time.
double run_one(const Bytes& bytes, std::uint64_t number, const std::string& what,
               const Options& o) {
  g_crash_path = o.artifact_prefix + "crash-" + std::to_string(number);
  g_crash_note = "fuzz replay: input " + std::to_string(number) + " (" + what + ") written to " +
                 g_crash_path + "\n";
  g_current = bytes.data();
  g_current_size = bytes.size();
  const auto t0 = std::chrono::steady_clock::now();
  // A copy in a buffer of exactly its size, so ASan sees reads past the end (as libFuzzer does).
  const std::unique_ptr<std::uint8_t[]> exact(
      new std::uint8_t[std::max<std::size_t>(bytes.size(), 1)]);
  std::memcpy(exact.get(), bytes.data(), bytes.size());
  (void)LLVMFuzzerTestOneInput(exact.get(), bytes.size());
  g_current = nullptr;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  std::vector<Input> corpus;
  try {
    o = parse_args(argc, argv);
    corpus = read_corpus(o.corpus);
  } catch (const std::exception& e) {
    std::cerr << argv[0] << ": " << e.what() << "\n"
              << "usage: " << argv[0]
              << " <corpus-dir> [--mutations N] [--seed S] [--max-len BYTES]"
                 " [--artifact-prefix PATH] [--only K]\n";
    return 2;
  }
  // A sanitizer's own handlers (ASan takes SIGSEGV/SIGBUS/SIGFPE) stay: they report first, then
  // abort or exit, which reaches this handler or the death callback.
  for (const int sig : {SIGABRT, SIGILL, SIGSEGV, SIGBUS, SIGFPE}) {
    struct sigaction current {};
    if (::sigaction(sig, nullptr, &current) == 0 && current.sa_handler == SIG_DFL) {
      std::signal(sig, on_fatal_signal);
    }
  }
#if defined(__SANITIZE_ADDRESS__)
  __sanitizer_set_death_callback(write_current_input);
#endif

  const auto t0 = std::chrono::steady_clock::now();
  double slowest = 0.0;
  std::string slowest_what;
  std::uint64_t number = 0;
  const auto account = [&](double seconds, const std::string& what) {
    if (seconds > slowest) slowest = seconds, slowest_what = what;
  };
  for (const auto& input : corpus) {
    if (!o.only || *o.only == number)
      account(run_one(input.bytes, number, input.name, o), input.name);
    ++number;
  }
  Rng rng(o.seed);
  for (std::uint64_t m = 0; m < o.mutations; ++m, ++number) {
    // Every mutant is derived (from the same stream) whether or not it runs, so --only K sees
    // exactly the K-th input of the full sequence.
    const Input& base = corpus[rng.below(corpus.size())];
    const Input& other = corpus[rng.below(corpus.size())];
    Bytes b = base.bytes;
    if (b.size() > o.max_len) b.resize(o.max_len);
    const std::size_t edits = 1 + rng.below(4);
    for (std::size_t e = 0; e < edits; ++e)
      mutate_once(b, other.bytes, rng, o.max_len);
    if (o.only && *o.only != number) continue;
    const std::string what = "mutant " + std::to_string(m) + " of " + base.name;
    account(run_one(b, number, what, o), what);
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "fuzz replay: " << corpus.size() << " corpus inputs + " << o.mutations
            << " mutants (seed " << o.seed << ") clean in " << total << " s; slowest input "
            << slowest * 1e3 << " ms (" << slowest_what << ")\n";
  return 0;
}
