// Progress of a multi-run study on stderr: done/total, elapsed time, an ETA and the case
// just finished, on one line redrawn in place on a terminal; otherwise a line per 10 % or
// per 30 s (logs stay short). Printed whatever --minloglevel is: with --minloglevel=2 it and
// the errors are all a study prints.
#ifndef PERCHLAND_APPS_PROGRESS_H_
#define PERCHLAND_APPS_PROGRESS_H_

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace perchland {
namespace app {

class ProgressLine {
 public:
  using Clock = std::chrono::steady_clock;
  // `what`: the unit counted ("runs", "cases"); `already`: done before this process started
  // (a resumed study), left out of the rate; `start`: when the work began (the line may be
  // made at the first report, once the total is known).
  ProgressLine(int total, const char* what, int already = 0, Clock::time_point start = Clock::now())
      : total_(total),
        already_(already),
        what_(what),
        tty_(isatty(fileno(stderr))),
        start_(start),
        last_print_(start_) {}

  // Work found on the way (a study's second pass) raises the total.
  void SetTotal(int total) { total_ = total; }

  void Update(int done, const std::string& current = "") {
    const auto now = Clock::now();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const bool decile = (10 * done) / total_ != (10 * (done - 1)) / total_;
    const bool due = std::chrono::duration<double>(now - last_print_).count() >= 30.0;
    if (!tty_ && !(done == total_ || decile || due)) return;
    last_print_ = now;
    std::string eta = "--:--";
    const int fresh = done - already_;
    if (fresh > 0 && done < total_) eta = FormatDuration(elapsed / fresh * (total_ - done));
    if (done == total_) eta = "0:00";
    const std::string last = current.empty() ? "" : " (" + current + ")";
    std::fprintf(stderr, "%s%d/%d %s, %s elapsed, ETA %s%s", tty_ ? "\r\033[K" : "", done, total_,
                 what_, FormatDuration(elapsed).c_str(), eta.c_str(), last.c_str());
    if (!tty_ || done == total_) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  static std::string FormatDuration(double seconds) {
    const long s = static_cast<long>(seconds + 0.5);
    char buf[32];
    if (s >= 3600)
      std::snprintf(buf, sizeof(buf), "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
    else
      std::snprintf(buf, sizeof(buf), "%ld:%02ld", s / 60, s % 60);
    return buf;
  }
  int total_, already_;
  const char* what_;
  bool tty_;
  Clock::time_point start_, last_print_;
};

}  // namespace app
}  // namespace perchland

#endif  // PERCHLAND_APPS_PROGRESS_H_
