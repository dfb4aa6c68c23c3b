// Writing result files so that a reader (or a resumed study) never sees half of one.
#ifndef PERCHLAND_IO_ATOMIC_FILE_H_
#define PERCHLAND_IO_ATOMIC_FILE_H_

#include <string>

namespace perchland {

// Writes `text` to `path` atomically: to path + ".tmp", then renamed into place, so that
// `path` holds either its old content or all of the new. Throws InputError naming the path.
void WriteTextFileAtomically(const std::string& path, const std::string& text);

}  // namespace perchland

#endif  // PERCHLAND_IO_ATOMIC_FILE_H_
