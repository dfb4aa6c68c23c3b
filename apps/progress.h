// A progress bar on stderr for multi-run studies: redrawn in place on a terminal, one line
// per 10 % otherwise (logs stay short).
#ifndef PERCHLAND_APPS_PROGRESS_H_
#define PERCHLAND_APPS_PROGRESS_H_

#include <unistd.h>

#include <cstdio>
#include <string>

namespace perchland {
namespace app {

inline void ShowProgress(int done, int total, const char* what) {
  static const bool tty = isatty(fileno(stderr));
  const int width = 40, filled = width * done / total;
  if (tty) {
    std::fprintf(stderr, "\r[%s%s] %d/%d %s", std::string(filled, '#').c_str(),
                 std::string(width - filled, ' ').c_str(), done, total, what);
    if (done == total) std::fprintf(stderr, "\n");
  } else if (done == total || (10 * done) / total != (10 * (done - 1)) / total) {
    std::fprintf(stderr, "%d/%d %s\n", done, total, what);
  }
}

}  // namespace app
}  // namespace perchland

#endif  // PERCHLAND_APPS_PROGRESS_H_
