#include "netcatch/core/rng.h"

namespace netcatch {

std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

std::uint64_t RngStreams::StreamSeed(std::string_view name) const {
  std::uint64_t h = 0xCBF29CE484222325ull;  // FNV-1a of the stream name
  for (unsigned char c : name) h = (h ^ c) * 0x100000001B3ull;
  return SplitMix64(SplitMix64(seed_) ^ h);
}

}  // namespace netcatch
