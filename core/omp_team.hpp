#pragma once
/// @file omp_team.hpp
/// Where a parallel kernel runs: core/simulation.cpp runs its bodies side by side, one OpenMP thread each
/// (for_each_body), and a parallel loop inside that region would run on one thread (nested regions are
/// inactive). The kernels that spread a large body over the team (the multifrontal factorisation, the blocked
/// solve of W) then make their work tasks of that team instead, which a thread whose own body is done picks up.

#include <omp.h>

namespace softinv {

/// True inside an active parallel region of more than one thread.
inline bool in_parallel_team() { return omp_in_parallel() != 0 && omp_get_num_threads() > 1; }

}  // namespace softinv
