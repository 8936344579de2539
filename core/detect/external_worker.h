#pragma once
// An external worker process (see detect/worker_protocol.h for the protocol): started with
// fork/exec on first use, spoken to with JSON lines over pipes, watched with poll() and
// time-outs. A worker that crashes, hangs or answers garbage costs the request it was working
// on (a per-request error string) and is restarted for the next request, up to a restart
// limit; it never throws and never brings the tool down.
//
// The worker's stdin is one end of a Unix socket pair (a write to a dead worker then fails
// instead of raising SIGPIPE in the tool), stdout and stderr are pipes; stderr is drained while
// waiting, into stderr_log if set, so a chatty worker cannot block: only its last 2 KiB are
// kept in memory, at most kMaxStderrLog bytes go into the log, and each drain reads a bounded
// amount, so a worker flooding stderr still meets its time-outs. An answer line longer than
// kMaxLine cannot be an answer: the worker is stopped (the rest of that line would otherwise be
// read as the next answers) and restarted for the next request. The worker runs in its own
// process group, which is killed as a whole (children such as a `sleep` included).
//
// Thread-safety: an ExternalWorker is not thread-safe; use one per thread (each its own process).
// The calls block the calling thread for at most the configured time-outs (plus kill_grace).
#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <sys/types.h>
#include <vector>

#include "detect/worker_protocol.h"

namespace hocap::detect {

struct WorkerConfig {
  std::vector<std::string> command;  // argv; command[0] is a path or a name looked up on PATH
  WorkerKind kind = WorkerKind::Segmenter;
  std::chrono::milliseconds request_timeout{60000};
  std::chrono::milliseconds handshake_timeout{30000};
  std::chrono::milliseconds kill_grace{500};  // SIGTERM, this long, then SIGKILL
  int max_restarts = 3;                        // restarts in a row without an answer between them
  std::filesystem::path stderr_log;            // the worker's stderr is appended here; empty: drained
  std::filesystem::path working_dir;           // empty: the tool's
};

// The command as one line, for logs and run.json.
std::string commandLine(const WorkerConfig& config);

struct WorkerResult {
  bool ok = false;
  nlohmann::json answer;  // the worker's answer when ok (validated by validateAnswer())
  std::string error;      // one line when !ok: "worker crashed (exit 1)", "no answer within 2 s", ...
};

class ExternalWorker {
 public:
  static constexpr std::size_t kMaxLine = std::size_t{64} << 20;       // bytes of one answer line
  static constexpr std::size_t kMaxStderrLog = std::size_t{64} << 20;  // bytes written to stderr_log
  // Throws std::invalid_argument for a bad configuration: an empty command, a command not
  // found on PATH or not executable (the message names it). Does not start the process.
  explicit ExternalWorker(WorkerConfig config);
  ~ExternalWorker();  // stops the worker
  ExternalWorker(const ExternalWorker&) = delete;
  ExternalWorker& operator=(const ExternalWorker&) = delete;

  // Sends one request (its "id" is replaced by the worker's own counter) and waits for its
  // answer. Starts or restarts the worker as needed. Never throws for worker misbehaviour.
  WorkerResult request(nlohmann::json request);

  // Starts the worker and does the handshake now; returns an error (empty when running).
  std::string start();
  void stop();  // closes stdin, waits kill_grace for the exit, then SIGTERM / SIGKILL

  bool running() const { return pid_ > 0; }
  const WorkerInfo& info() const { return info_; }  // from the handshake
  int restarts() const { return restarts_; }  // all restarts so far
  const std::string& executable() const { return executable_; }
  std::string stderrTail() const { return stderrTail_; }  // the last ~2 KB the worker wrote to stderr

 private:
  enum class Read { Line, Eof, Timeout, Oversize };
  Read readLine(std::string& line, std::chrono::steady_clock::time_point deadline);
  bool writeAll(const std::string& text, std::chrono::steady_clock::time_point deadline);
  void drainStderr();
  std::string reap(bool kill);  // waits for (or kills) the process; returns "exit 1", "signal 11 (...)"
  std::string spawn();
  std::string timeoutText(std::chrono::milliseconds t) const;

  WorkerConfig config_;
  std::string executable_;
  pid_t pid_ = -1;
  int in_ = -1, out_ = -1, err_ = -1, log_ = -1;
  void clearOutput();
  void writeLog(const char* data, std::size_t n);
  // Bytes read from stdout: outBuffer_[outStart_, ...) is not consumed yet, and holds no
  // newline before outScanned_ (so each byte is searched once however a line arrives).
  std::string outBuffer_;
  std::size_t outStart_ = 0, outScanned_ = 0;
  std::size_t logBytes_ = 0;  // written to stderr_log so far
  std::string stderrTail_;
  WorkerInfo info_;
  long long nextId_ = 1;
  int starts_ = 0;
  int restarts_ = 0;       // all of them
  int restartsInRow_ = 0;  // since the last good answer
  std::string lastError_;
  std::string disabledError_;
};

// Per-frame requests through one worker: every frame gets a result, failures included, so a
// stage can report the failed frames and complete the rest. Once the worker is beyond its
// restart limit the remaining frames fail at once with that reason; so do cancelled ones.
struct FrameRequest {
  int frame = -1;
  nlohmann::json request;
};
struct FrameResult {
  int frame = -1;
  WorkerResult result;
};
std::vector<FrameResult> runFrameRequests(ExternalWorker& worker, const std::vector<FrameRequest>& requests,
                                          const std::function<void(int done, int total)>& progress = {},
                                          const std::atomic<bool>* cancel = nullptr);

}  // namespace hocap::detect
