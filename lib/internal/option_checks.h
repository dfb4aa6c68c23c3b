// Internal: the checks behind the Options::Validate() functions (Ceres' IsValid pattern):
// each appends "Struct::field: what is wrong" to a list of problems.
#ifndef PERCHLAND_INTERNAL_OPTION_CHECKS_H_
#define PERCHLAND_INTERNAL_OPTION_CHECKS_H_

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace perchland {
namespace internal {

class OptionChecks {
 public:
  explicit OptionChecks(const char* owner) : owner_(owner) {}

  // value >= lo (and finite for doubles).
  template <typename T>
  OptionChecks& AtLeast(const char* field, T value, T lo) {
    if (!(value >= lo) || !std::isfinite(static_cast<double>(value)))
      Add(field, "must be at least " + Str(lo) + ", is " + Str(value));
    return *this;
  }
  // value > lo (finite, or +inf when allow_infinity).
  OptionChecks& Above(const char* field, double value, double lo, bool allow_infinity = false) {
    if (!(value > lo) || (!allow_infinity && !std::isfinite(value)))
      Add(field, "must be above " + Str(lo) + (allow_infinity ? "" : " and finite") + ", is " +
                     Str(value));
    return *this;
  }
  // lo < value < hi.
  OptionChecks& Between(const char* field, double value, double lo, double hi) {
    if (!(value > lo && value < hi))
      Add(field, "must be in (" + Str(lo) + ", " + Str(hi) + "), is " + Str(value));
    return *this;
  }
  OptionChecks& That(bool ok, const char* field, const std::string& what) {
    if (!ok) Add(field, what);
    return *this;
  }
  // Problems of a nested options struct, prefixed already (validate it first: the order in
  // which a call's arguments are evaluated is unspecified).
  OptionChecks& Nested(bool ok, const std::string& error) {
    if (!ok) problems_.push_back(error);
    return *this;
  }

  // True when nothing is wrong; else *error (when given) lists every problem.
  bool Done(std::string* error) const {
    if (problems_.empty()) return true;
    if (error) {
      error->clear();
      for (size_t i = 0; i < problems_.size(); ++i) *error += (i ? "; " : "") + problems_[i];
    }
    return false;
  }

 private:
  template <typename T>
  static std::string Str(T v) {
    std::ostringstream os;
    os << v;
    return os.str();
  }
  void Add(const char* field, const std::string& what) {
    problems_.push_back(std::string(owner_) + "::" + field + ": " + what);
  }
  const char* owner_;
  std::vector<std::string> problems_;
};

}  // namespace internal
}  // namespace perchland

#endif  // PERCHLAND_INTERNAL_OPTION_CHECKS_H_
