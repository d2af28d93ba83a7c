#include "tools/cli/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace oanet::cli {
namespace {

std::string duration(double seconds) {
  const auto s = static_cast<long long>(std::llround(std::max(0.0, seconds)));
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", s / 3600, s / 60 % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%lld:%02lld", s / 60, s % 60);
  return buf;
}

}  // namespace

ProgressBar::ProgressBar(std::string label, std::int64_t total, std::string unit, std::FILE* out)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      out_(out),
      interactive_(isatty(fileno(out)) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_ - std::chrono::seconds(1)) {}

ProgressBar::~ProgressBar() {
  if (!finished_) finish(status_);
}

double ProgressBar::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

std::string ProgressBar::format(const std::string& label, std::int64_t done, std::int64_t total,
                                double elapsed_s, const std::string& unit,
                                const std::string& status, int width) {
  std::string line = label;
  if (total > 0) {
    const double fraction = std::clamp(static_cast<double>(done) / total, 0.0, 1.0);
    const int filled = static_cast<int>(fraction * width);
    line += " [" + std::string(filled, '#') + std::string(width - filled, '.') + "] ";
    line += std::to_string(done) + "/" + std::to_string(total);
  } else {
    line += " " + std::to_string(done);
  }
  const double rate = elapsed_s > 0 ? done / elapsed_s : 0.0;
  char buf[64];
  std::snprintf(buf, sizeof buf, " %.1f %s/s", rate, unit.c_str());
  line += buf;
  if (total > 0 && done < total && rate > 0)
    line += " ETA " + duration(static_cast<double>(total - done) / rate);
  else if (total > 0 && done >= total)
    line += " in " + duration(elapsed_s);
  if (!status.empty()) line += " " + status;
  return line;
}

void ProgressBar::update(std::int64_t done, const std::string& status) {
  done_ = done;
  status_ = status;
  if (!interactive_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ < std::chrono::milliseconds(100) && done != total_) return;
  last_draw_ = now;
  draw(false);
}

void ProgressBar::finish(const std::string& status) {
  if (finished_) return;
  finished_ = true;
  status_ = status;
  draw(true);
}

void ProgressBar::draw(bool final) {
  const std::string line = format(label_, done_, total_, elapsed(), unit_, status_);
  if (interactive_)
    std::fprintf(out_, "\r\033[K%s%s", line.c_str(), final ? "\n" : "");  // clear, redraw
  else
    std::fprintf(out_, "%s\n", line.c_str());
  std::fflush(out_);
}

}  // namespace oanet::cli
