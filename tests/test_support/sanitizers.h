// CUBEMAP_THREAD_SANITIZER is defined to 1 in a build under ThreadSanitizer, with either
// compiler: GCC says so with __SANITIZE_THREAD__, clang with __has_feature(thread_sanitizer).
#pragma once

#if defined(__SANITIZE_THREAD__)
#define CUBEMAP_THREAD_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define CUBEMAP_THREAD_SANITIZER 1
#endif
#endif
