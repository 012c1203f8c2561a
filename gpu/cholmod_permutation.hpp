#pragma once
/// @file cholmod_permutation.hpp
/// The fill-reducing permutation of a CHOLMOD symbolic factor, as the GPU backends that analyse with CHOLMOD
/// (gpu-sparse, gpu-multifrontal) keep it, and their check that the factor fits 32-bit indices.
/// Internal to gpu/ (the header includes cholmod.h).

#include <cholmod.h>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/errors.hpp"

namespace softinv::gpu {

/// perm and perm_inv of L: (P A Pᵀ)(i, j) = A(perm[i], perm[j]), perm_inv[perm[i]] = i. Throws
/// InvalidArgument, naming `backend`, when L has 2^31 values or more.
inline void cholmod_permutation(const cholmod_factor& L, const char* backend, std::vector<std::int32_t>& perm,
                                std::vector<std::int32_t>& perm_inv) {
  if (L.xsize > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    throw InvalidArgument(std::string(backend) +
                          ": expected a factor of fewer than 2^31 values (32-bit indices), got " +
                          std::to_string(L.xsize));
  const auto* p = static_cast<const int*>(L.Perm);
  perm.assign(p, p + L.n);
  perm_inv.resize(perm.size());
  for (std::size_t i = 0; i < perm.size(); ++i)
    perm_inv[static_cast<std::size_t>(perm[i])] = static_cast<std::int32_t>(i);
}

}  // namespace softinv::gpu
