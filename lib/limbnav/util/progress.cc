#include "limbnav/util/progress.h"

#include <unistd.h>

#include <cstdio>

namespace limbnav {

namespace {
std::mutex stage_mutex;
std::string& Stage() {
  static std::string stage;
  return stage;
}
std::string StagePrefix() {
  std::lock_guard<std::mutex> lock(stage_mutex);
  return Stage().empty() ? std::string() : Stage() + ": ";
}
}  // namespace

void SetProgressStage(const std::string& stage) {
  std::lock_guard<std::mutex> lock(stage_mutex);
  Stage() = stage;
}

Progress::Progress(int total, std::string label, bool enabled)
    : total_(total),
      label_(std::move(label)),
      enabled_(enabled && total > 0),
      tty_(::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

Progress::~Progress() { Finish(); }

void Progress::Advance(int count) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ += count;
  if (!enabled_ || finished_) return;
  const auto now = std::chrono::steady_clock::now();
  const double since_draw_s =
      std::chrono::duration<double>(now - last_draw_).count();
  if ((tty_ && since_draw_s > 0.2) || (!tty_ && since_draw_s > 5.0)) {
    last_draw_ = now;
    Draw(false);
  }
}

void Progress::Finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!enabled_ || finished_) return;
  finished_ = true;
  Draw(true);
}

void Progress::Draw(bool final_line) {
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_)
          .count();
  const double fraction = total_ > 0 ? double(done_) / total_ : 1.0;
  const double left_s =
      done_ > 0 ? elapsed_s * (total_ - done_) / double(done_) : 0.0;
  char line[256];
  if (tty_) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(fraction * kWidth + 0.5);
    std::string bar(filled, '#');
    bar.resize(kWidth, '.');
    std::snprintf(line,
                  sizeof(line),
                  "\r%s[%s] %d/%d %s  %.0f s elapsed, %.0f s left   ",
                  StagePrefix().c_str(),
                  bar.c_str(),
                  done_,
                  total_,
                  label_.c_str(),
                  elapsed_s,
                  left_s);
    std::fputs(line, stderr);
    if (final_line) std::fputs("\n", stderr);
  } else {
    std::snprintf(line,
                  sizeof(line),
                  "progress: %s%d/%d %s (%.0f%%), %.0f s elapsed, %.0f s "
                  "left\n",
                  StagePrefix().c_str(),
                  done_,
                  total_,
                  label_.c_str(),
                  100.0 * fraction,
                  elapsed_s,
                  left_s);
    std::fputs(line, stderr);
  }
  std::fflush(stderr);
}

}  // namespace limbnav
