// The data files bundled with perchland (data/aircraft/*.yaml, data/scenarios/*.yaml): where
// the apps and the Python module find their defaults.
#ifndef PERCHLAND_IO_DATA_FILES_H_
#define PERCHLAND_IO_DATA_FILES_H_

#include <string>

namespace perchland {

// data/<relative> of the source tree perchland was built from when it exists there, else of
// the install prefix (<prefix>/share/perchland/<relative>). The file itself is not checked.
std::string BundledDataFile(const std::string& relative);

}  // namespace perchland

#endif  // PERCHLAND_IO_DATA_FILES_H_
