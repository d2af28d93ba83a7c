// A value of an option struct that cannot run: an unknown device, a precision the device lacks, no
// checkpoint to open. field() names the field ("device", "precision", "checkpoint", ...), what()
// says why and what to do without naming it, and each front end names the field its own way: the
// CLI as its flag (--precision), oanet::Matcher as MatcherOptions::precision.
#pragma once
#include <string>
#include <utility>

#include "base/error.h"

namespace oanet {

class OptionError : public Error {
 public:
  OptionError(std::string field, const std::string& reason)
      : Error(reason), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

}  // namespace oanet
