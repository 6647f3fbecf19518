// netcatch/core/rng.h — seeded, named per-run random streams.
//
// Every random draw in netcatch comes from a stream obtained here: RngStreams(seed).Stream("name").
// The stream's seed is a hash of the run seed and the stream's name, so adding a new stream never
// shifts the draws of the existing ones, and the same config + seed gives the same output.
// There is no global RNG.
#pragma once

#include <cstdint>
#include <random>
#include <string_view>

namespace netcatch {

/// SplitMix64 step: a good 64-bit mixer for deriving seeds.
std::uint64_t SplitMix64(std::uint64_t x);

class RngStreams {
 public:
  explicit RngStreams(std::uint64_t seed) : seed_(seed) {}
  std::uint64_t seed() const { return seed_; }
  /// Seed of the named stream (deterministic in seed and name).
  std::uint64_t StreamSeed(std::string_view name) const;
  /// A fresh generator for the named stream.
  std::mt19937_64 Stream(std::string_view name) const { return std::mt19937_64(StreamSeed(name)); }

 private:
  std::uint64_t seed_;
};

}  // namespace netcatch
