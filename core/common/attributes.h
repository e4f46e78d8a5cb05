#pragma once
/// @file
/// Compiler attributes of the hot paths.

/// SHOAL_FLATTEN marks a function whose every call is inlined into it (GCC's and Clang's
/// `flatten`): the simulation's RK4 step and the worst-case windows' steps, where it keeps every
/// value (SSE2, no contraction) and takes 10 % to 70 % of the time off. Under AddressSanitizer or
/// ThreadSanitizer it is empty: their instrumentation of a flattened function takes many minutes
/// to compile (core/sim/simulation.cc did not finish in 14 minutes).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define SHOAL_FLATTEN
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define SHOAL_FLATTEN
#else
#define SHOAL_FLATTEN [[gnu::flatten]]
#endif
#else
#define SHOAL_FLATTEN [[gnu::flatten]]
#endif
