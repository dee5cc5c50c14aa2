#pragma once
//! \file types.h
//! \brief Basic vector types, the log callback and the three error tiers used by every stage.
//!
//! Error tiers (STYLE.md):
//! - caller mistakes throw std::invalid_argument (documented with \pre / \throw);
//! - unreadable or invalid input throws InputError (the CLI exits 2);
//! - a stage that cannot produce a result for a valid input throws ProcessingError (the CLI exits 3);
//! - internal invariants are asserts.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace quadparam {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec2f = Eigen::Vector2f;
using Vec3f = Eigen::Vector3f;
using Vec4f = Eigen::Vector4f;

//! z component of the cross product of two plane vectors (twice the signed area of the triangle
//! they span; positive when b is counter-clockwise from a).
inline double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

//! Severity of a library log message.
enum class LogLevel { debug, info, warning };

//! Receives the library's messages; the library itself never prints. May be empty.
using LogCallback = std::function<void(LogLevel, std::string_view)>;

//! Unreadable or invalid input data. what() is one line: "<file>: <problem>".
class InputError : public std::runtime_error {
public:
  InputError(std::string file, const std::string& problem)
      : std::runtime_error(file + ": " + problem), file_(std::move(file)), problem_(problem) {}
  //! The file that was being read (may be empty for in-memory input).
  const std::string& file() const noexcept { return file_; }
  //! The problem, without the file name.
  const std::string& problem() const noexcept { return problem_; }

private:
  std::string file_;
  std::string problem_;
};

//! A stage could not produce a result for a valid input. what() is one line.
class ProcessingError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

//! Sends a message to an optional log callback.
inline void log_message(const LogCallback& log, LogLevel level, std::string_view message) {
  if (log) log(level, message);
}

} // namespace quadparam
