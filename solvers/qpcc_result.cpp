/// @file qpcc_result.cpp
#include "solvers/qpcc_result.hpp"

namespace softinv::qpcc {

const char* to_string(Status status) {
  switch (status) {
    case Status::solved: return "solved";
    case Status::local_optimum_at_pivot_limit: return "local_optimum_at_pivot_limit";
    case Status::infeasible: return "infeasible";
    case Status::indefinite: return "indefinite";
    case Status::numerical_failure: return "numerical_failure";
    case Status::time_limit: return "time_limit";
  }
  return "unknown";
}

}  // namespace softinv::qpcc
