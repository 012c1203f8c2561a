#pragma once
/// @file cholmod_settings.hpp
/// The cpu backend's CHOLMOD settings (ordering, supernodal analysis, relaxed amalgamation), in one place for
/// the backend and for the tests that drive CHOLMOD directly on the same supernodes.
/// Internal to cpu/ (the header includes cholmod.h).

#include <cholmod.h>

#include "cpu/cholmod_backend.hpp"

namespace softinv::cpu {

/// Sets a started cholmod_common to the cpu backend's settings; errors are not printed (the callers turn
/// them into exceptions).
inline void configure_cpu_common(cholmod_common& c, CholmodOrdering ordering) {
  c.print = 0;
  c.supernodal = CHOLMOD_SUPERNODAL;
  if (ordering == CholmodOrdering::Best) {  // both, keeping the one with the smaller factor
    c.nmethods = 2;
    c.method[0].ordering = CHOLMOD_AMD;
    c.method[1].ordering = CHOLMOD_METIS;
  } else {
    c.nmethods = 1;
    c.method[0].ordering = ordering == CholmodOrdering::Metis ? CHOLMOD_METIS : CHOLMOD_AMD;
  }
  c.postorder = 1;
  // Relaxed supernodal amalgamation, coarser than CHOLMOD's default (nrelax 4/16/48, zrelax 0.8/0.1/0.05):
  // a soft robot's supernodes are small, and CHOLMOD's time there goes to per-supernode overhead (BLAS
  // calls of a few columns, OpenMP region entries, scatter) rather than to flops. Factor + W, medians,
  // interleaved runs (2-core AMD EPYC): trunk 2.49 -> 1.98 ms, wheel 3.73 -> 3.03 ms, the trunk and cup
  // side by side 11.2-11.5 -> 9.3-9.4 ms; 4x box 29.0 -> 27.6 ms, 16x box 219 -> 219 ms (its supernodes
  // are large already; the correction's solve is 1-3 ms slower there).
  c.nrelax[0] = 16;
  c.nrelax[1] = 64;
  c.nrelax[2] = 128;
  c.zrelax[0] = 0.8;
  c.zrelax[1] = 0.2;
  c.zrelax[2] = 0.1;
}

}  // namespace softinv::cpu
