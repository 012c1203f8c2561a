#pragma once
/// @file serial_openmp_scope.hpp
/// Makes the OpenMP parallel regions started by the calling thread serial for the lifetime of the scope.
///
/// Debian's CHOLMOD (SuiteSparse 5.12) is built with CHOLMOD_OMP_NUM_THREADS = 4: inside the supernodal
/// factorisation it forks a team of 4 threads for each supernode big enough (clearing it, scattering A into
/// it, assembling each descendant's update), whatever the machine has. On 2 shared cores that is a fork and
/// join per supernode with twice as many threads as cores: in bench_compliance (trunk_and_cup, serial bodies)
/// the factorisation of both bodies took 269 ms with those regions and 15 ms without. The backend calls CHOLMOD inside this scope and parallelises itself instead (blocks of
/// rows, bodies). max-active-levels-var is a per-task ICV (OpenMP 5.0; libgomp since GCC 11), so other
/// threads, and the caller's own regions after the scope, are unaffected.

#include <omp.h>

namespace softinv::cpu {

class SerialOpenMpScope {
 public:
  SerialOpenMpScope() : saved_(omp_get_max_active_levels()) { omp_set_max_active_levels(0); }
  ~SerialOpenMpScope() { omp_set_max_active_levels(saved_); }
  SerialOpenMpScope(const SerialOpenMpScope&) = delete;
  SerialOpenMpScope& operator=(const SerialOpenMpScope&) = delete;

 private:
  int saved_;
};

}  // namespace softinv::cpu
