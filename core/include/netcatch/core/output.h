// netcatch/core/output.h — writers for run outputs: CSV with named columns, JSON (nlohmann), and
// NPZ (numpy's zip of .npy arrays, stored uncompressed) for large arrays such as node trajectories.
#pragma once

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "netcatch/core/status.h"

namespace netcatch {

/// Row-at-a-time CSV writer; numbers printed with 17 significant digits (lossless).
class CsvWriter {
 public:
  CsvWriter(const std::string& path, const std::vector<std::string>& header);
  void Row(const double* values, std::size_t n);
  void Row(const std::vector<double>& values) { Row(values.data(), values.size()); }

 private:
  std::ofstream out_;
  std::size_t columns_;
};

/// One array for an NPZ archive: shape and little-endian data (float64 or int32).
struct NpyArray {
  std::string name;
  std::vector<std::size_t> shape;
  std::vector<double> f64;       // used when is_int is false
  std::vector<std::int32_t> i32; // used when is_int is true
  bool is_int = false;
};

/// Writes arrays as an uncompressed .npz archive readable by numpy.load.
void WriteNpz(const std::string& path, const std::vector<NpyArray>& arrays);

/// Writes JSON with 2-space indentation.
void WriteJson(const std::string& path, const nlohmann::json& j);

/// The status as JSON {"status", "solver_flag", "message", "t_reached"}.
nlohmann::json ToJson(const RunStatus& s);

/// Writes a text file whole; throws std::runtime_error on failure.
void WriteText(const std::string& path, const std::string& text);

}  // namespace netcatch
