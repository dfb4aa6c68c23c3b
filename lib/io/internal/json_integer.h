// Internal to io/: integers read back from JSON records. nlohmann's get<int>() converts a
// floating-point or out-of-range number by a plain cast, undefined behaviour on a record
// edited or cut by hand (1e47 for a count); these accept only an integral number that fits.
#ifndef PERCHLAND_IO_INTERNAL_JSON_INTEGER_H_
#define PERCHLAND_IO_INTERNAL_JSON_INTEGER_H_

#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace perchland {
namespace internal {

// Thrown for a field that is not an integral number in the target type's range.
class JsonIntegerError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The value of `v` as Int; throws JsonIntegerError naming `what` if `v` is not an integral
// JSON number (a float such as 3.0 is refused too) or does not fit Int.
template <typename Int>
Int JsonIntegerValue(const nlohmann::json& v, const std::string& what) {
  static_assert(std::is_integral<Int>::value, "JsonInteger reads integral types");
  using Limits = std::numeric_limits<Int>;
  if (v.is_number_unsigned()) {
    const std::uint64_t u = v.get<std::uint64_t>();
    if (u <= static_cast<std::uint64_t>(Limits::max())) return static_cast<Int>(u);
  } else if (v.is_number_integer()) {
    const std::int64_t i = v.get<std::int64_t>();
    const bool fits =
        i < 0 ? (Limits::is_signed && i >= static_cast<std::int64_t>(Limits::min()))
              : static_cast<std::uint64_t>(i) <= static_cast<std::uint64_t>(Limits::max());
    if (fits) return static_cast<Int>(i);
  }
  throw JsonIntegerError("\"" + what + "\" is not an integer in range: " + v.dump());
}

// j[key] as Int (j.at(key) throws if missing).
template <typename Int>
Int JsonInteger(const nlohmann::json& j, const char* key) {
  return JsonIntegerValue<Int>(j.at(key), key);
}

// j[key] as Int, or `fallback` when the key is absent (records written before the field).
template <typename Int>
Int JsonIntegerOr(const nlohmann::json& j, const char* key, Int fallback) {
  return j.contains(key) ? JsonIntegerValue<Int>(j.at(key), key) : fallback;
}

}  // namespace internal
}  // namespace perchland

#endif  // PERCHLAND_IO_INTERNAL_JSON_INTEGER_H_
