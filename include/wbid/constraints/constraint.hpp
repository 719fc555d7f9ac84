#pragma once
// Constraint: inequality rows lower <= A y <= upper that the solution must satisfy.
#include <string>

#include "wbid/linear_rows.hpp"

namespace wbid {

class ContactSet;

class Constraint {
 public:
  explicit Constraint(std::string name) : name_(std::move(name)) {}
  virtual ~Constraint() = default;
  const std::string& name() const { return name_; }
  bool enabled() const { return enabled_; }
  void set_enabled(bool enabled) { enabled_ = enabled; }
  virtual void compute(const RobotState& state, const ContactSet& contacts, LinearRows& rows) = 0;
  /// What binds a row's bound, for the active-constraint report (e.g. "velocity").
  virtual const char* bound_source(int row, bool upper) const { return ""; }

 private:
  std::string name_;
  bool enabled_ = true;
};

}  // namespace wbid
