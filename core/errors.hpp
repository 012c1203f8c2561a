#pragma once
/// @file errors.hpp
/// Typed exceptions. Every error names its cause and the offending value (file and line for parsers,
/// body and element for meshes, row for constraints). Solver outcomes are status values, not exceptions.

#include <cstddef>
#include <stdexcept>
#include <string>

namespace softinv {

/// Base of every softinv exception.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A bad argument: the message says "expected X, got Y".
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

/// A malformed input file; the message names the file and the line (text) or byte offset (binary).
class ParseError : public Error {
 public:
  ParseError(const std::string& file, std::size_t line, const std::string& what)
      : Error(file + ":" + std::to_string(line) + ": " + what), file_(file), line_(line) {}
  [[nodiscard]] const std::string& file() const { return file_; }
  /// 1-based line for text formats, byte offset for binary ones.
  [[nodiscard]] std::size_t line() const { return line_; }

 private:
  std::string file_;
  std::size_t line_;
};

/// A mesh that cannot be simulated (degenerate or inverted tetrahedra, bad indices); names the element.
class MeshError : public Error {
 public:
  using Error::Error;
};

/// A numerical failure: a NaN, a factorisation that is not positive definite. Names step and quantity.
class NumericalError : public Error {
 public:
  using Error::Error;
};

/// A backend that was not compiled in; the message names the CMake option that enables it.
class NotCompiledError : public Error {
 public:
  using Error::Error;
};

/// A GPU backend asked for on a machine without a usable CUDA device.
class NoDeviceError : public Error {
 public:
  using Error::Error;
};

/// A failed CUDA, cuSPARSE, cuBLAS or cuSOLVER call: names the call, the status code and its text.
class CudaError : public Error {
 public:
  CudaError(const std::string& library, const std::string& call, int code, const std::string& text)
      : Error(library + " error " + std::to_string(code) + " (" + text + ") in " + call), code_(code) {}
  [[nodiscard]] int code() const { return code_; }

 private:
  int code_;
};

}  // namespace softinv
