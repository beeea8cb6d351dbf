// hqd/errors.h -- the library's exception hierarchy.
//
// Every failure the user can cause (bad file, bad mesh, bad loops) is an `InvalidInput` or a
// `TopologyError` whose what() is one line naming the problem; the CLI maps both to exit code 2.
// `SolverError` is an internal failure (exit code 1); `Cancelled` is raised when a progress
// callback returns false.
#pragma once

#include <stdexcept>
#include <string>

namespace hqd {

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};
/// Malformed or unusable input: unreadable file, bad loops file, degenerate geometry.
struct InvalidInput : Error {
  using Error::Error;
};
/// The mesh or the loops have the wrong topology: open, non-manifold, genus 0, bad loop set.
struct TopologyError : Error {
  using Error::Error;
};
/// An internal numerical failure.
struct SolverError : Error {
  using Error::Error;
};
/// The progress callback asked to stop.
struct Cancelled : Error {
  using Error::Error;
};

}  // namespace hqd
