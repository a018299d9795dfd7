// Whether this translation unit is built with AddressSanitizer (GCC's __SANITIZE_ADDRESS__, clang's
// __has_feature): what cannot work under it (locking its shadow memory) or is too slow there.
#pragma once

namespace palpa {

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

}  // namespace palpa
