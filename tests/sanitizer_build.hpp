#pragma once
/// @file sanitizer_build.hpp
/// Whether the tests are compiled with AddressSanitizer: GCC defines __SANITIZE_ADDRESS__, Clang answers
/// __has_feature(address_sanitizer). SOFTINV_ADDRESS_SANITIZER (0 or 1) is for what only the preprocessor can
/// leave out (replacement allocators, LeakSanitizer hooks); kAddressSanitizer for everything else, such as
/// the robots' full default scenarios, which skip there (about 10 times slower; their first-steps tests cover
/// the same loop).

#if defined(__SANITIZE_ADDRESS__)
#define SOFTINV_ADDRESS_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SOFTINV_ADDRESS_SANITIZER 1
#endif
#endif
#ifndef SOFTINV_ADDRESS_SANITIZER
#define SOFTINV_ADDRESS_SANITIZER 0
#endif

namespace softinv::testing {

inline constexpr bool kAddressSanitizer = SOFTINV_ADDRESS_SANITIZER != 0;

}  // namespace softinv::testing
