// The messages SUNDIALS writes to stderr during a solve, caught so that they reach the caller's report.
//
// deal.II 9.4's IDA wrapper keeps IDA's memory private, so IDA's own error-handler hook (IDASetErrHandlerFn)
// cannot be reached; IDA then prints its warnings ("[IDASLS WARNING] idaLsPerf ...") straight to stderr, where
// they interleave with progress output and are lost to the report. StderrCapture redirects file descriptor 2
// to a temporary file for its lifetime and hands back what was written, split into SUNDIALS messages (one
// line each) and any other text, which it writes back to stderr unchanged. File descriptor 2 belongs to the
// process: one capture at a time (Layer1D runs its transients one after another), never from two threads.
#pragma once

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

namespace vibrheo::fem {

class StderrCapture {
public:
  StderrCapture();
  ~StderrCapture();  ///< restores stderr (if finish() was not called) and forwards what was caught
  StderrCapture(const StderrCapture&) = delete;
  StderrCapture& operator=(const StderrCapture&) = delete;
  /// Restores stderr; returns the SUNDIALS messages, one line each ("IDASLS WARNING idaLsPerf: at t = ...");
  /// any other text caught is written back to stderr.
  std::vector<std::string> finish();

private:
  void restore_descriptor();  ///< fd 2 back to what it was
  std::FILE* file_ = nullptr;
  int saved_fd_ = -1;
};

/// Splits text written by SUNDIALS into one line per message ("[MODULE KIND]  function\n  text\n");
/// text outside such blocks goes to `other`.
std::vector<std::string> split_sundials_messages(const std::string& text, std::string& other);

/// Groups repeated messages (the same text up to its numbers) into one line each, in order of first
/// appearance: "32 x IDASLS WARNING idaLsPerf (t = 2.48 - 3.1): poor iterative algorithm performance. ...".
std::vector<std::string> condense_solver_messages(const std::vector<std::string>& messages);

/// A third-party exception as one line for a user: for a deal.II exception its message alone (print_info:
/// no file, line, condition or stack trace), for others what(); whitespace runs collapsed to one space.
std::string one_line_message(const std::exception& e);

}  // namespace vibrheo::fem
