#include "detect/external_worker.h"

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <poll.h>
#include <stdexcept>
#include <sys/socket.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace hocap::detect {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

constexpr std::size_t kStderrTail = 2048;
// One drain reads at most this much, then returns to the poll that keeps the time-outs.
constexpr std::size_t kDrainPerCall = std::size_t{1} << 20;

std::string resolveExecutable(const std::string& name) {
  namespace fs = std::filesystem;
  if (name.empty()) throw std::invalid_argument("worker command is empty");
  auto usable = [](const fs::path& p) {
    std::error_code ec;
    return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
  };
  if (name.find('/') != std::string::npos) {
    std::error_code ec;
    if (!fs::exists(name, ec)) throw std::invalid_argument("worker command not found: '" + name + "'");
    if (!usable(name)) throw std::invalid_argument("worker command is not an executable file: '" + name + "'");
    return name;
  }
  const char* env = std::getenv("PATH");
  const std::string path = env ? env : "/usr/local/bin:/usr/bin:/bin";
  std::size_t begin = 0;
  while (begin <= path.size()) {
    std::size_t end = path.find(':', begin);
    if (end == std::string::npos) end = path.size();
    const std::string dir = end > begin ? path.substr(begin, end - begin) : ".";
    const fs::path candidate = fs::path(dir) / name;
    if (usable(candidate)) return candidate.string();
    begin = end + 1;
  }
  throw std::invalid_argument("worker command not found on PATH: '" + name + "'");
}

int remainingMs(Clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
  if (left <= 0) return 0;
  return left > 1000000 ? 1000000 : static_cast<int>(left);
}

void closeFd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

void setNonBlocking(int fd) { ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK); }

std::string statusText(int status) {
  if (WIFEXITED(status)) return "exit " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) {
    const char* name = ::strsignal(WTERMSIG(status));
    return "signal " + std::to_string(WTERMSIG(status)) + (name ? std::string(", ") + name : std::string());
  }
  return "status " + std::to_string(status);
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

}  // namespace

ExternalWorker::ExternalWorker(WorkerConfig config) : config_(std::move(config)) {
  if (config_.command.empty()) throw std::invalid_argument("worker command is empty");
  executable_ = resolveExecutable(config_.command.front());
  if (!config_.working_dir.empty() && !std::filesystem::is_directory(config_.working_dir))
    throw std::invalid_argument("worker working folder does not exist: '" + config_.working_dir.string() + "'");
  if (!config_.stderr_log.empty()) {
    log_ = ::open(config_.stderr_log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (log_ < 0)
      throw std::invalid_argument("cannot open the worker log '" + config_.stderr_log.string() +
                                  "': " + std::strerror(errno));
  }
  if (config_.max_restarts < 0) config_.max_restarts = 0;
}

ExternalWorker::~ExternalWorker() {
  stop();
  closeFd(log_);
}

std::string ExternalWorker::timeoutText(std::chrono::milliseconds t) const {
  const auto ms = t.count();
  if (ms % 1000 == 0) return std::to_string(ms / 1000) + " s";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f s", static_cast<double>(ms) / 1000.0);
  return buf;
}

// Up to kMaxStderrLog bytes, then one line saying the rest was dropped: a worker writing
// without end must not fill the disk.
void ExternalWorker::writeLog(const char* data, std::size_t n) {
  if (log_ < 0 || logBytes_ > kMaxStderrLog) return;
  std::string note;
  if (n > kMaxStderrLog - logBytes_) {
    n = kMaxStderrLog - logBytes_;
    note = "\n[hocap: the worker's stderr passed " + std::to_string(kMaxStderrLog >> 20) + " MiB in this log; the rest is not logged]\n";
  }
  auto put = [&](const char* p, std::size_t len) {
    std::size_t done = 0;
    while (done < len) {
      const ssize_t w = ::write(log_, p + done, len - done);
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) return;
      done += static_cast<std::size_t>(w);
    }
  };
  put(data, n);
  put(note.data(), note.size());
  logBytes_ += n + (note.empty() ? 0 : 1);  // past the cap once the note is written
}

void ExternalWorker::drainStderr() {
  if (err_ < 0) return;
  char buf[4096];
  for (std::size_t taken = 0; taken < kDrainPerCall;) {
    const ssize_t n = ::read(err_, buf, sizeof buf);
    if (n > 0) {
      const auto got = static_cast<std::size_t>(n);
      taken += got;
      writeLog(buf, got);
      stderrTail_.append(buf, got);
      if (stderrTail_.size() > kStderrTail) stderrTail_.erase(0, stderrTail_.size() - kStderrTail);
      continue;
    }
    if (n == 0) closeFd(err_);  // the worker closed its stderr
    else if (errno == EINTR) continue;
    return;
  }
}

void ExternalWorker::clearOutput() {
  outBuffer_.clear();
  outStart_ = outScanned_ = 0;
}

bool ExternalWorker::writeAll(const std::string& text, Clock::time_point deadline) {
  std::size_t done = 0;
  while (done < text.size()) {
    if (in_ < 0) return false;
    const ssize_t n = ::send(in_, text.data() + done, text.size() - done, MSG_NOSIGNAL);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      pollfd fds[2] = {{in_, POLLOUT, 0}, {err_, POLLIN, 0}};
      const int left = remainingMs(deadline);
      if (left == 0) return false;
      if (::poll(fds, 2, left) < 0 && errno != EINTR) return false;
      if (fds[1].revents) drainStderr();
      continue;
    }
    return false;  // EPIPE and the like: the worker is gone
  }
  return true;
}

ExternalWorker::Read ExternalWorker::readLine(std::string& line, Clock::time_point deadline) {
  for (;;) {
    // Only bytes not searched before: a long line arriving in 64 KiB reads is scanned once,
    // not once per read.
    const auto nl = outBuffer_.find('\n', outScanned_);
    if (nl != std::string::npos) {
      line.assign(outBuffer_, outStart_, nl - outStart_);
      outStart_ = outScanned_ = nl + 1;
      return Read::Line;
    }
    // No whole line left: the consumed lines go now, once before each read (not per line).
    outBuffer_.erase(0, outStart_);
    outStart_ = 0;
    outScanned_ = outBuffer_.size();
    if (outBuffer_.size() > kMaxLine) {
      clearOutput();
      return Read::Oversize;
    }
    if (out_ < 0) return Read::Eof;
    pollfd fds[2] = {{out_, POLLIN, 0}, {err_, POLLIN, 0}};
    const int left = remainingMs(deadline);
    if (left == 0) return Read::Timeout;
    const int r = ::poll(fds, 2, left);
    if (r < 0) {
      if (errno == EINTR) continue;
      return Read::Eof;
    }
    if (r == 0) return Read::Timeout;
    if (fds[1].revents) drainStderr();
    if (fds[0].revents) {
      char buf[65536];
      const ssize_t n = ::read(out_, buf, sizeof buf);
      if (n > 0) outBuffer_.append(buf, static_cast<std::size_t>(n));
      else if (n == 0) {
        closeFd(out_);
        clearOutput();  // a half-written line of a dying worker is not an answer
        return Read::Eof;
      } else if (errno != EINTR && errno != EAGAIN) {
        closeFd(out_);
        return Read::Eof;
      }
    }
  }
}

std::string ExternalWorker::reap(bool kill) {
  if (pid_ <= 0) return {};
  closeFd(in_);  // a polite worker exits on end of input
  // Waits, without reaping, until the worker has exited: its process group can still be
  // signalled safely then (children it left behind, such as a `sleep`, go with it).
  auto exited = [&](std::chrono::milliseconds within) {
    const auto deadline = Clock::now() + within;
    for (;;) {
      siginfo_t info{};
      if (::waitid(P_PID, static_cast<id_t>(pid_), &info, WEXITED | WNOHANG | WNOWAIT) != 0) return errno == ECHILD;
      if (info.si_pid == pid_) return true;
      if (Clock::now() >= deadline) return false;
      drainStderr();
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  };
  if (!kill && !exited(config_.kill_grace)) kill = true;
  if (kill) {
    ::kill(-pid_, SIGTERM);
    ::kill(pid_, SIGTERM);
    if (!exited(config_.kill_grace)) {
      ::kill(-pid_, SIGKILL);
      ::kill(pid_, SIGKILL);
      exited(std::chrono::milliseconds(5000));
    }
  }
  ::kill(-pid_, SIGKILL);  // whatever is left of the group
  int status = 0;
  std::string text;
  pid_t r;
  do r = ::waitpid(pid_, &status, 0);
  while (r < 0 && errno == EINTR);
  text = r == pid_ ? statusText(status) : "status unknown";
  drainStderr();
  closeFd(out_);
  closeFd(err_);
  clearOutput();
  pid_ = -1;
  return text;
}

void ExternalWorker::stop() {
  if (pid_ > 0) reap(false);
}

std::string ExternalWorker::spawn() {
  stderrTail_.clear();
  int inPair[2], outPipe[2], errPipe[2], execPipe[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, inPair) != 0)
    return std::string("could not start worker: ") + std::strerror(errno);
  if (::pipe2(outPipe, O_CLOEXEC) != 0) {
    const int e = errno;
    ::close(inPair[0]), ::close(inPair[1]);
    return std::string("could not start worker: ") + std::strerror(e);
  }
  if (::pipe2(errPipe, O_CLOEXEC) != 0 || ::pipe2(execPipe, O_CLOEXEC) != 0) {
    const int e = errno;
    for (int fd : {inPair[0], inPair[1], outPipe[0], outPipe[1]}) ::close(fd);
    return std::string("could not start worker: ") + std::strerror(e);
  }
  // Everything the child needs is prepared before fork(): only async-signal-safe calls after it.
  std::vector<std::string> args = config_.command;
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string cwd = config_.working_dir.string();

  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    for (int fd : {inPair[0], inPair[1], outPipe[0], outPipe[1], errPipe[0], errPipe[1], execPipe[0], execPipe[1]})
      ::close(fd);
    return std::string("could not start worker: fork: ") + std::strerror(e);
  }
  if (pid == 0) {
    ::setpgid(0, 0);
    ::dup2(inPair[1], 0);
    ::dup2(outPipe[1], 1);
    ::dup2(errPipe[1], 2);
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    for (int s : {SIGPIPE, SIGTERM, SIGINT, SIGHUP, SIGCHLD}) ::sigaction(s, &dfl, nullptr);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    if (!cwd.empty() && ::chdir(cwd.c_str()) != 0) {
      const int e = errno;
      [[maybe_unused]] auto w = ::write(execPipe[1], &e, sizeof e);
      ::_exit(127);
    }
    ::execv(executable_.c_str(), argv.data());
    const int e = errno;
    [[maybe_unused]] auto w = ::write(execPipe[1], &e, sizeof e);
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also from this side, whichever runs first
  ::close(inPair[1]);
  ::close(outPipe[1]);
  ::close(errPipe[1]);
  ::close(execPipe[1]);
  int childErrno = 0;
  ssize_t n;
  do n = ::read(execPipe[0], &childErrno, sizeof childErrno);
  while (n < 0 && errno == EINTR);
  ::close(execPipe[0]);
  pid_ = pid;
  in_ = inPair[0];
  out_ = outPipe[0];
  err_ = errPipe[0];
  setNonBlocking(in_);
  setNonBlocking(out_);
  setNonBlocking(err_);
  if (n == static_cast<ssize_t>(sizeof childErrno)) {
    reap(false);
    return "could not start worker '" + executable_ + "': " + std::strerror(childErrno);
  }

  // The handshake. Lines that are not JSON (banners of libraries) are tolerated here.
  const auto deadline = Clock::now() + config_.handshake_timeout;
  // A worker that died before reading the hello is reported by its exit, as at end of output.
  const bool sent = writeAll(helloMessage(config_.kind).dump() + "\n", deadline);
  std::string line, lastGarbage;
  for (;;) {
    const Read r = sent ? readLine(line, deadline) : remainingMs(deadline) == 0 ? Read::Timeout : Read::Eof;
    if (r == Read::Timeout) {
      reap(true);
      return "worker handshake failed: no \"ready\" within " + timeoutText(config_.handshake_timeout) +
             (lastGarbage.empty() ? "" : " (last line: " + excerpt(lastGarbage) + ")");
    }
    if (r == Read::Oversize) {
      reap(true);  // the rest of that line is still coming: nothing after it can be trusted
      return "worker handshake failed: a line longer than " + std::to_string(kMaxLine >> 20) + " MiB (worker stopped)";
    }
    if (r == Read::Eof) {
      const std::string status = reap(false);
      const std::string tail = trim(stderrTail_);
      return "worker handshake failed: worker exited (" + status + ")" +
             (tail.empty() ? "" : ": " + excerpt(tail.substr(tail.find_last_of('\n') == std::string::npos ? 0 : tail.find_last_of('\n') + 1), 200));
    }
    line = trim(line);
    if (line.empty()) continue;
    const auto parsed = parseAnswerLine(line);
    if (!parsed || !parsed->is_object()) {
      lastGarbage = line;
      continue;
    }
    const json& answer = *parsed;
    const std::string error = validateReady(answer, config_.kind, info_);
    if (!error.empty()) {
      reap(true);
      return "worker handshake failed: " + error;
    }
    return {};
  }
}

std::string commandLine(const WorkerConfig& config) {
  std::string line;
  for (const auto& w : config.command) line += (line.empty() ? "" : " ") + w;
  return line;
}

std::string ExternalWorker::start() {
  if (pid_ > 0) return {};
  if (starts_ > 0) {
    if (restartsInRow_ >= config_.max_restarts) {
      if (disabledError_.empty())
        disabledError_ = "worker disabled after " + std::to_string(restartsInRow_) + " restart" +
                         (restartsInRow_ == 1 ? "" : "s") + " in a row without an answer" +
                         (lastError_.empty() ? "" : " (last: " + lastError_ + ")");
      return disabledError_;
    }
    ++restarts_;
    ++restartsInRow_;
  }
  ++starts_;
  std::string error = spawn();
  if (!error.empty()) lastError_ = error;
  return error;
}

WorkerResult ExternalWorker::request(json request) {
  WorkerResult result;
  auto fail = [&](std::string error) {
    result.ok = false;
    result.error = std::move(error);
    lastError_ = result.error;
    return result;
  };
  if (!request.is_object()) return fail("request is not a JSON object");
  if (const std::string error = start(); !error.empty()) return fail(error);

  const long long id = nextId_++;
  request["id"] = id;
  drainStderr();
  stderrTail_.clear();  // what the worker writes from now on explains this request's fate
  const auto deadline = Clock::now() + config_.request_timeout;
  auto lastStderrLine = [&] {
    const std::string tail = trim(stderrTail_);
    if (tail.empty()) return std::string();
    const auto nl = tail.find_last_of('\n');
    return ": " + excerpt(nl == std::string::npos ? tail : tail.substr(nl + 1), 200);
  };
  auto gone = [&] {
    const std::string status = reap(false);
    const bool clean = status == "exit 0";
    return fail(std::string(clean ? "worker quit (" : "worker crashed (") + status + ")" +
                (clean ? " before answering" : "") + lastStderrLine());
  };
  if (!writeAll(request.dump() + "\n", deadline)) {
    if (remainingMs(deadline) == 0) {
      reap(true);
      return fail("worker does not read its input (" + timeoutText(config_.request_timeout) + ")");
    }
    return gone();
  }
  std::string line;
  for (;;) {
    const Read r = readLine(line, deadline);
    if (r == Read::Timeout) {
      reap(true);
      return fail("no answer within " + timeoutText(config_.request_timeout) + " (worker stopped)");
    }
    if (r == Read::Oversize) {
      // The rest of the line would be read as the next answers: a fresh worker instead.
      reap(true);
      return fail("answer line longer than " + std::to_string(kMaxLine >> 20) + " MiB: worker stopped, restarted for the next request");
    }
    if (r == Read::Eof) return gone();
    line = trim(line);
    if (line.empty()) continue;
    auto parsed = parseAnswerLine(line);
    if (!parsed) return fail("answer is not JSON: " + excerpt(line));
    json answer = std::move(*parsed);
    // A late answer to a request that already timed out or failed: skip it.
    if (isLateAnswer(answer, id)) continue;
    if (std::string error = validateAnswer(request, answer); !error.empty()) return fail(error);
    result.ok = true;
    result.answer = std::move(answer);
    restartsInRow_ = 0;  // it works: a crash on one odd frame later is not a broken worker
    return result;
  }
}

std::vector<FrameResult> runFrameRequests(ExternalWorker& worker, const std::vector<FrameRequest>& requests,
                                          const std::function<void(int, int)>& progress,
                                          const std::atomic<bool>* cancel) {
  std::vector<FrameResult> results;
  results.reserve(requests.size());
  const int total = static_cast<int>(requests.size());
  for (const auto& r : requests) {
    FrameResult fr;
    fr.frame = r.frame;
    if (cancel && cancel->load()) fr.result.error = "cancelled";
    else fr.result = worker.request(r.request);
    results.push_back(std::move(fr));
    if (progress) progress(static_cast<int>(results.size()), total);
  }
  return results;
}

}  // namespace hocap::detect
