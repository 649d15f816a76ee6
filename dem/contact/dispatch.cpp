// SPDX-License-Identifier: GPL-3.0-or-later
#include "dem/contact/dispatch.hpp"

#include <cstdlib>

#include "common/error.hpp"

namespace ws::dem::simd {

const char* name(Level level) {
  switch (level) {
    case Level::Auto: return "auto";
    case Level::Scalar: return "scalar";
    case Level::SSE2: return "sse2";
    case Level::AVX2: return "avx2";
    case Level::AVX512: return "avx512";
  }
  return "?";
}

bool supported(Level level) {
  switch (level) {
    case Level::Auto:
    case Level::Scalar:
    case Level::SSE2: return true;  // baseline x86-64
    case Level::AVX2: return __builtin_cpu_supports("avx2");
    case Level::AVX512: return __builtin_cpu_supports("avx512f");
  }
  return false;
}

Level widest() {
  if (supported(Level::AVX512)) return Level::AVX512;
  if (supported(Level::AVX2)) return Level::AVX2;
  return Level::SSE2;
}

Level default_level() { return supported(Level::AVX2) ? Level::AVX2 : Level::Scalar; }

Level parse(const std::string& text, const std::string& key) {
  for (Level l : {Level::Auto, Level::Scalar, Level::SSE2, Level::AVX2, Level::AVX512})
    if (text == name(l)) return l;
  throw InputError(key + " = '" + text + "': not a pair-loop level (allowed: auto, scalar, sse2, avx2, avx512)");
}

Level resolve(Level requested) {
  Level level = requested;
  std::string from = "the requested pair-loop level";
  if (level == Level::Auto) {
    if (const char* env = std::getenv("WETSHEAR_SIMD"); env != nullptr && *env != '\0') {
      level = parse(env, "WETSHEAR_SIMD");
      from = "WETSHEAR_SIMD";
      if (level == Level::Auto) return widest();
    } else {
      return default_level();
    }
  }
  if (!supported(level))
    throw InputError(from + " = '" + name(level) + "': this CPU does not run it (allowed here: scalar, sse2" +
                     (supported(Level::AVX2) ? ", avx2" : "") + (supported(Level::AVX512) ? ", avx512" : "") + ")");
  return level;
}

}  // namespace ws::dem::simd
