// netcatch/core/output.h — writers for run outputs: CSV with named columns, JSON (nlohmann), and
// NPZ (numpy's zip of .npy arrays, stored uncompressed) for large arrays such as node trajectories.
#pragma once

#include <cmath>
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
  /// Flushes and closes the file; throws std::runtime_error when a write failed (disk full).
  /// The destructor closes too, silently: call Close() where a lost row must be an error.
  void Close();

 private:
  std::string path_;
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

/// x as a JSON number, or null when it is not finite (JSON has no NaN or infinity; nlohmann would
/// write null anyway, this makes it explicit where a figure can be undefined).
inline nlohmann::json JsonNumberOrNull(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

/// Writes JSON with 2-space indentation.
void WriteJson(const std::string& path, const nlohmann::json& j);

/// The status as JSON {"status", "solver_flag", "message", "t_reached"}.
nlohmann::json ToJson(const RunStatus& s);

/// Writes a text file whole; throws std::runtime_error on failure. WriteText, WriteJson and
/// WriteNpz write to "<path>.tmp-<pid>" and rename it over path: a process killed while it writes
/// leaves the old file (or none) and a temporary, never a cut file under the final name.
void WriteText(const std::string& path, const std::string& text);

/// Writes an 8-bit PNG image (ISO/IEC 15948: IHDR, one zlib-deflated IDAT with filter type 0 on every
/// row, IEND) of `channels` = 1 (grey), 3 (R G B) or 4 (R G B A) interleaved bytes per pixel, rows top
/// to bottom, `stride` bytes apart (0: width * channels). Written whole as WriteText does. Our own
/// writer (zlib only) so that the netcatch program does not load OpenCV's image codecs, whose
/// dependency tree (GDAL, HDF5, ...) costs ~0.1 s of CPU at every process start. Throws
/// std::invalid_argument for a size or channel count out of range, std::runtime_error on failure.
void WritePng(const std::string& path, int width, int height, int channels, const unsigned char* data,
              std::size_t stride = 0);

/// An output folder written under a temporary name beside its final one and moved into place whole
/// when complete (issue 13): a run killed at any moment leaves the final folder absent, or as the
/// previous run left it; never a half-written folder that looks complete (a status file beside cut
/// data or beside another run's data). The temporary folder is "<final>.incomplete-<pid>-<k>"; one
/// left by a killed run holds no status file and can be removed.
///
/// A re-run replaces the folder whole (renameat2 RENAME_EXCHANGE, then the previous contents are
/// removed): files of the previous run that this one does not write (nodes.npz of a run with
/// output.nodes=true, a picture) do not survive beside the new status file. Because of that, an
/// existing folder that is not empty and holds no config.resolved.yaml (every netcatch output folder
/// has one) is refused: check it with RefusalReason() before the run starts.
class StagedDir {
 public:
  /// Creates the temporary folder (and the final folder's parent); throws std::runtime_error
  /// naming the folder when it cannot.
  explicit StagedDir(const std::string& final_dir);
  /// Not committed (an exception, an early return): removes the temporary folder.
  ~StagedDir();
  StagedDir(const StagedDir&) = delete;
  StagedDir& operator=(const StagedDir&) = delete;

  /// Where to write the outputs until Commit().
  const std::string& path() const { return tmp_; }
  const std::string& final_path() const { return final_; }
  /// Moves the folder into place (replacing a previous one whole); throws std::runtime_error on failure.
  void Commit();

  /// Empty when final_dir may be written: absent (under a folder, or under folders still to create),
  /// an empty folder or a netcatch output folder.
  /// Otherwise the reason, for a "--out: ..." config error (exit 2, before anything is written).
  static std::string RefusalReason(const std::string& final_dir);

 private:
  std::string final_, tmp_;
  bool committed_ = false;
};

}  // namespace netcatch
