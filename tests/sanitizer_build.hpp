#pragma once
/// @file sanitizer_build.hpp
/// Whether the tests are compiled with AddressSanitizer: GCC defines __SANITIZE_ADDRESS__, Clang answers
/// __has_feature(address_sanitizer). The robots' full default scenarios skip there (about 10 times slower;
/// their first-steps tests cover the same loop).

namespace softinv::testing {

#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kAddressSanitizer = true;
#else
inline constexpr bool kAddressSanitizer = false;
#endif
#else
inline constexpr bool kAddressSanitizer = false;
#endif

}  // namespace softinv::testing
