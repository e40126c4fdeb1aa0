#pragma once
// OMNIFORM_TARGET_CLONES("avx2", "default"): GCC's function multiversioning
// (one body compiled per listed ISA, the loader's ifunc resolver picks the
// one the CPU runs) where it is safe, the plain function elsewhere:
//  - only on x86-64 (the ISA names are x86's; another machine builds the
//    portable body);
//  - not under ThreadSanitizer: an ifunc resolver runs while the program is
//    loaded, before TSan's runtime is initialized, and the instrumented
//    resolver crashes before main().
// The clones compute the same bytes as the default body (the renderer's
// files are built with -ffp-contract=off: no FMA in the wider ISAs), so a
// run's output does not depend on the CPU.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_THREAD__)
#define OMNIFORM_TARGET_CLONES(...) __attribute__((target_clones(__VA_ARGS__)))
#else
#define OMNIFORM_TARGET_CLONES(...)
#endif
