#pragma once
// The ways a job can be refused or stopped, each naming what was wrong.

#include <stdexcept>
#include <string>

namespace easel::pipeline {

/// A job input (a file given by the user) is missing, unreadable or inconsistent with the others.
class InputError : public std::runtime_error {
 public:
  InputError(std::string input, std::string reason)
      : std::runtime_error("input '" + input + "': " + reason),
        input_(std::move(input)),
        reason_(std::move(reason)) {}
  [[nodiscard]] const std::string& input() const { return input_; }
  /// What is wrong, without the input's name.
  [[nodiscard]] const std::string& reason() const { return reason_; }

 private:
  std::string input_;
  std::string reason_;
};

/// A parameter is unknown, of the wrong type or out of range. `field` is the dotted path, e.g.
/// "disparity.num_disparities".
class ParamError : public std::runtime_error {
 public:
  ParamError(std::string field, std::string reason)
      : std::runtime_error("parameter '" + field + "': " + reason),
        field_(std::move(field)),
        reason_(std::move(reason)) {}
  [[nodiscard]] const std::string& field() const { return field_; }
  /// What is wrong, without the field's name.
  [[nodiscard]] const std::string& reason() const { return reason_; }

 private:
  std::string field_;
  std::string reason_;
};

/// A stage ran and failed.
class StageError : public std::runtime_error {
 public:
  StageError(std::string stage, std::string reason)
      : std::runtime_error("stage '" + stage + "': " + reason),
        stage_(std::move(stage)),
        reason_(std::move(reason)) {}
  [[nodiscard]] const std::string& stage() const { return stage_; }
  [[nodiscard]] const std::string& reason() const { return reason_; }

 private:
  std::string stage_;
  std::string reason_;
};

/// The arm's controller did not confirm the arm at rest when the job ended: the job fails, and its
/// record carries the message as an alarm (protocol::Job::alarm) for a person to check the arm.
class ArmAlarm : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace easel::pipeline
