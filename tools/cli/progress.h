// A one-line progress bar for long work (synth, dump, train, eval), on stderr:
//   synth [########........] 12/100 3.2 it/s ETA 0:28 loss=0.31
// On a terminal it is redrawn in place, at most 10 times a second. When stderr is not a terminal
// (logs, CI, pipes) nothing is printed until finish(), which prints the final line once, so logs
// are not flooded with carriage returns.
#pragma once
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace oanet::cli {

class ProgressBar {
 public:
  // |total| ≤ 0: unknown (no bar, no ETA). |unit| names the rate ("it/s", "pairs/s").
  ProgressBar(std::string label, std::int64_t total, std::string unit = "it",
              std::FILE* out = stderr);
  ~ProgressBar();  // finishes the line if finish() was not called
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // |done| items finished; |status| is appended (e.g. "loss=0.312").
  void update(std::int64_t done, const std::string& status = "");
  // Prints the final line (also when not a terminal) and ends it with a newline.
  void finish(const std::string& status = "");

  // The line for the given state (no carriage return or newline); |width| is the bar's width.
  static std::string format(const std::string& label, std::int64_t done, std::int64_t total,
                            double elapsed_s, const std::string& unit, const std::string& status,
                            int width = 30);

 private:
  void draw(bool final);
  double elapsed() const;

  std::string label_, unit_, status_;
  std::int64_t total_, done_ = 0;
  std::FILE* out_;
  bool interactive_, finished_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace oanet::cli
