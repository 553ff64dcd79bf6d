// Progress of a long run on stderr: a bar redrawn in place on a terminal, a
// line every few seconds otherwise (logs, CI). Thread-safe.
#ifndef LIMBNAV_UTIL_PROGRESS_H_
#define LIMBNAV_UTIL_PROGRESS_H_

#include <chrono>
#include <mutex>
#include <string>

namespace limbnav {

// The name of the stage under way, printed before every progress line of
// this process ("process nominal: [####....] 120/865 frames ..."), so that
// the bars of a multi-stage command say what they count. Empty: none.
void SetProgressStage(const std::string& stage);

class Progress {
 public:
  // total: number of items; label: what is counted ("frames", "runs").
  // enabled = false makes every call a no-op (quiet mode, tests).
  Progress(int total, std::string label, bool enabled = true);
  ~Progress();

  // Marks `count` more items done and redraws if due.
  void Advance(int count = 1);
  // Prints the final line (called by the destructor if not called before).
  void Finish();

  int done() const { return done_; }

 private:
  void Draw(bool final_line);

  const int total_;
  const std::string label_;
  const bool enabled_;
  const bool tty_;
  int done_ = 0;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
  std::mutex mutex_;
};

}  // namespace limbnav

#endif  // LIMBNAV_UTIL_PROGRESS_H_
