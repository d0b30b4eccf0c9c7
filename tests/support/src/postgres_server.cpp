#include "easel/testing/postgres_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <grp.h>
#include <libpq-fe.h>
#include <netinet/in.h>
#include <pwd.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <vector>

namespace easel::testing {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

// Who the server runs as: this process's user, or `postgres` when this process is root.
struct Account {
  bool switch_user = false;
  uid_t uid = 0;
  gid_t gid = 0;
};

std::optional<Account> server_account(std::string& why_not) {
  if (::geteuid() != 0) return Account{};
  const passwd* pw = ::getpwnam("postgres");
  if (pw == nullptr) {
    why_not = "running as root, and there is no 'postgres' user to run the server as";
    return std::nullopt;
  }
  return Account{true, pw->pw_uid, pw->pw_gid};
}

bool has_server(const fs::path& bin) {
  return ::access((bin / "initdb").c_str(), X_OK) == 0 &&
         ::access((bin / "postgres").c_str(), X_OK) == 0;
}

std::string pg_config_bindir() {
  FILE* p = ::popen("pg_config --bindir 2>/dev/null", "r");
  if (p == nullptr) return {};
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p) != nullptr)
    out += buf;
  ::pclose(p);
  while (!out.empty() && (out.back() == '\n' || out.back() == ' '))
    out.pop_back();
  return out;
}

// Runs `args` (a program found on PATH unless the first is a path) with stdout and stderr into
// `log_fd`, as `as`, dying with this thread.
pid_t spawn(const Account& as, const std::vector<std::string>& args, int log_fd) {
  std::vector<std::string> copy = args;
  std::vector<char*> argv;
  for (auto& a : copy)
    argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::system_error(errno, std::generic_category(), "fork");
  if (pid == 0) {
    // Only async-signal-safe calls between fork and exec: the test process has threads.
    const int null = ::open("/dev/null", O_RDONLY);
    ::dup2(null, STDIN_FILENO);
    ::dup2(log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    // The server must not keep the test's sockets (a listening port, a client connection) open.
    if (::close_range(3, ~0U, 0) != 0) {
      for (int fd = 3; fd < 1024; ++fd)
        ::close(fd);
    }
    if (as.switch_user &&
        (::setgroups(0, nullptr) != 0 || ::setgid(as.gid) != 0 || ::setuid(as.uid) != 0))
      ::_exit(126);
    // After setuid, which clears it.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(125);
    ::execvp(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

// The exit status, or nullopt when it is still running after `timeout`.
std::optional<int> wait_exit(pid_t pid, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    int status = 0;
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (r < 0) return -1;
    if (Clock::now() >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

std::uint16_t free_loopback_port() {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  if (s < 0 || ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    if (s >= 0) ::close(s);
    throw std::system_error(errno, std::generic_category(), "a free loopback port");
  }
  ::close(s);
  return ntohs(a.sin_port);
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string random_hex(std::size_t n) {
  std::random_device rd;
  std::string out;
  for (std::size_t i = 0; i < n; ++i)
    out += "0123456789abcdef"[rd() % 16];
  return out;
}

int open_log(const fs::path& p) {
  const int fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::system_error(errno, std::generic_category(), "open " + p.string());
  return fd;
}

void hand_over(const fs::path& p, const Account& as) {
  if (as.switch_user && ::chown(p.c_str(), as.uid, as.gid) != 0)
    throw std::system_error(errno, std::generic_category(), "chown " + p.string());
}

// Runs `args` as `as` to its end (at most 120 s), its output into `log`. Throws with the log
// when it fails.
void run_to_end(const Account& as, const std::vector<std::string>& args, const fs::path& log,
                const std::string& what) {
  const int fd = open_log(log);
  const pid_t pid = spawn(as, args, fd);
  ::close(fd);
  const auto status = wait_exit(pid, std::chrono::seconds(120));
  if (!status) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
  }
  if (status != 0)
    throw std::runtime_error("PostgreSQL test server: " + what + " failed:\n" + read_file(log));
}

// initdb takes seconds, most of a server's start: it runs once per PostgreSQL installation and
// user into a template folder under the temp directory, which every server copies. Made under
// a lock (test processes start together) and published by a rename, so a half-made one is
// never seen; a stale one from an interrupted run is made again. Delete it freely.
fs::path cluster_template(const fs::path& bin, const Account& as, const std::string& user) {
  // v1: the initdb options below; a change of them needs a new name.
  const fs::path dir =
      fs::temp_directory_path() /
      ("easel-pg-template-v1-" + std::to_string(std::hash<std::string>{}(bin.string())) + "-" +
       std::to_string(as.switch_user ? as.uid : ::geteuid()));
  if (fs::exists(dir / "password")) return dir;
  const int lock = ::open((dir.string() + ".lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
  if (lock < 0 || ::flock(lock, LOCK_EX) != 0) {
    if (lock >= 0) ::close(lock);
    throw std::system_error(errno, std::generic_category(), "lock " + dir.string() + ".lock");
  }
  struct Unlock {
    int fd;
    ~Unlock() { ::close(fd); }
  } unlock{lock};
  if (fs::exists(dir / "password")) return dir;  // made by another process meanwhile
  const fs::path draft = dir.string() + ".draft";
  fs::remove_all(draft);
  fs::create_directory(draft);
  fs::permissions(draft, fs::perms::owner_all);
  hand_over(draft, as);
  const std::string password = random_hex(24);
  { std::ofstream(draft / "pwfile") << password << "\n"; }
  hand_over(draft / "pwfile", as);
  run_to_end(as,
             {(bin / "initdb").string(), "-D", (draft / "data").string(), "-U", user,
              "--pwfile=" + (draft / "pwfile").string(), "--auth-host=scram-sha-256",
              "--auth-local=trust", "-E", "UTF8", "--no-locale", "--no-sync"},
             draft / "initdb.log", "initdb");
  fs::remove(draft / "pwfile");
  { std::ofstream(draft / "password") << password; }
  fs::remove_all(dir);
  fs::rename(draft, dir);
  return dir;
}

}  // namespace

std::optional<fs::path> PostgresServer::find_binaries(std::string& why_not) {
  if (const fs::path dir = pg_config_bindir(); !dir.empty() && has_server(dir)) return dir;
  std::error_code ec;
  std::vector<std::pair<int, fs::path>> found;
  for (const auto& e : fs::directory_iterator("/usr/lib/postgresql", ec)) {
    const std::string version = e.path().filename().string();
    if (has_server(e.path() / "bin") && !version.empty() &&
        std::all_of(version.begin(), version.end(), [](char c) { return c >= '0' && c <= '9'; }))
      found.emplace_back(std::stoi(version), e.path() / "bin");
  }
  if (found.empty()) {
    why_not = "no initdb and postgres in `pg_config --bindir` or /usr/lib/postgresql/*/bin";
    return std::nullopt;
  }
  return std::max_element(found.begin(), found.end())->second;
}

PostgresServer* PostgresServer::shared(std::string& why_not) {
  static std::mutex mutex;
  static std::unique_ptr<PostgresServer> server;
  static std::string reason;
  const std::lock_guard lock(mutex);
  if (!server && reason.empty()) {
    const auto bin = find_binaries(reason);
    if (bin && server_account(reason)) server = std::make_unique<PostgresServer>(*bin);
  }
  why_not = reason;
  return server.get();
}

PostgresServer::PostgresServer(const fs::path& bin) : bin_(bin) {
  std::string why_not;
  const auto as = server_account(why_not);
  if (!as) throw std::runtime_error("PostgreSQL test server: " + why_not);
  const fs::path from = cluster_template(bin_, *as, user_);
  password_ = read_file(from / "password");
  dir_ = fs::temp_directory_path() / ("easel-pg-" + random_hex(12));
  fs::create_directory(dir_);
  fs::permissions(dir_, fs::perms::owner_all);
  hand_over(dir_, *as);
  try {
    // As the server's user, so that the copy is its own; -a keeps the modes postgres insists on.
    run_to_end(*as, {"cp", "-a", (from / "data").string(), (dir_ / "data").string()},
               dir_ / "copy.log", "copying the cluster template");
    start_postmaster();
  } catch (...) {
    std::error_code ec;
    fs::remove_all(dir_, ec);
    throw;
  }
}

void PostgresServer::start_postmaster() {
  std::string why_not;
  const Account as = *server_account(why_not);
  // The port is free when chosen and may be taken before postgres binds it (tests run in
  // parallel): then postgres exits saying so, and another port is tried.
  for (int attempt = 0; attempt < 5; ++attempt) {
    port_ = free_loopback_port();
    const int log = open_log(dir_ / "postgres.log");
    pid_ =
        spawn(as,
              {(bin_ / "postgres").string(), "-D", (dir_ / "data").string(), "-p",
               std::to_string(port_), "-c", "listen_addresses=127.0.0.1", "-c",
               "unix_socket_directories=" + dir_.string(), "-c", "fsync=off", "-c",
               "synchronous_commit=off", "-c", "full_page_writes=off", "-c", "shared_buffers=32MB"},
              log);
    ::close(log);
    const std::string ping = uri() + "?connect_timeout=2";
    const auto deadline = Clock::now() + std::chrono::seconds(30);
    while (Clock::now() < deadline) {
      if (PQping(ping.c_str()) == PQPING_OK) return;
      if (wait_exit(pid_, std::chrono::milliseconds(50))) {
        pid_ = -1;
        break;
      }
    }
    const std::string text = read_file(dir_ / "postgres.log");
    if (pid_ > 0) {
      stop();
      throw std::runtime_error("PostgreSQL test server: not ready within 30 s:\n" + text);
    }
    if (text.find("could not bind") == std::string::npos &&
        text.find("in use") == std::string::npos)
      throw std::runtime_error("PostgreSQL test server: postgres exited:\n" + text);
  }
  throw std::runtime_error("PostgreSQL test server: no free port in 5 attempts");
}

void PostgresServer::stop() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGQUIT);  // immediate shutdown: the data is scratch
  if (!wait_exit(pid_, std::chrono::seconds(10))) {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
  pid_ = -1;
}

PostgresServer::~PostgresServer() {
  stop();
  std::error_code ec;
  fs::remove_all(dir_, ec);
}

std::string PostgresServer::uri(const std::string& database) const {
  return "postgresql://" + user_ + ":" + password_ + "@127.0.0.1:" + std::to_string(port_) + "/" +
         database;
}

std::string PostgresServer::query(const std::string& database, const std::string& sql) {
  PGconn* c = PQconnectdb((uri(database) + "?connect_timeout=5").c_str());
  std::unique_ptr<PGconn, void (*)(PGconn*)> owned(c, &PQfinish);
  if (PQstatus(c) != CONNECTION_OK)
    throw std::runtime_error("PostgreSQL test server: connect: " + std::string(PQerrorMessage(c)));
  std::unique_ptr<PGresult, void (*)(PGresult*)> r(PQexec(c, sql.c_str()), &PQclear);
  const auto status = PQresultStatus(r.get());
  if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) {
    throw std::runtime_error("PostgreSQL test server: " + sql + ": " +
                             PQresultErrorMessage(r.get()));
  }
  return PQntuples(r.get()) > 0 && PQnfields(r.get()) > 0 ? PQgetvalue(r.get(), 0, 0) : "";
}

std::string PostgresServer::create_database() {
  std::string name;
  {
    const std::lock_guard lock(mutex_);
    name = "db_" + std::to_string(++databases_);
  }
  (void)query("postgres", "CREATE DATABASE " + name);
  return uri(name);
}

}  // namespace easel::testing
