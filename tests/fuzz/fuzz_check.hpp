#pragma once
// Invariant checks shared by the fuzz targets. A failed check prints what was violated and
// aborts, which libFuzzer (and the plain replay driver) report as a crash with the input saved.
#include <cstdio>
#include <cstdlib>

#define FUZZ_CHECK(cond, ...)                                                     \
  do {                                                                            \
    if (!(cond)) {                                                                \
      std::fprintf(stderr, "%s:%d: invariant violated: %s\n  ", __FILE__, __LINE__, \
                   #cond);                                                        \
      std::fprintf(stderr, __VA_ARGS__);                                          \
      std::fprintf(stderr, "\n");                                                 \
      std::abort();                                                               \
    }                                                                             \
  } while (0)

#include <cstdarg>

// FUZZ_VERBOSE=1: the targets say what happened to each input (for checking seeds by hand).
inline bool fuzz_verbose() {
  static const bool v = [] {
    const char* s = std::getenv("FUZZ_VERBOSE");
    return s && *s == '1';
  }();
  return v;
}
inline void fuzz_note(const char* fmt, ...) {
  if (!fuzz_verbose()) return;
  va_list ap;
  va_start(ap, fmt);
  std::vfprintf(stderr, fmt, ap);
  va_end(ap);
  std::fputc('\n', stderr);
}
