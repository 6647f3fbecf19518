#include "netcatch/core/output.h"

#include <fcntl.h>  // AT_FDCWD (renameat2 is in <cstdio> with _GNU_SOURCE)
#include <signal.h>
#include <unistd.h>
#include <zlib.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace netcatch {

namespace {
// "error writing PATH: <why>": the reason of the failed write (ENOSPC on a full disk, EFBIG past a
// file-size limit, EIO), when errno holds one. Writers clear errno when they open their file.
std::string WriteFailure(const std::string& path) {
  const int err = errno;
  return "error writing " + path + (err ? std::string(": ") + std::strerror(err) : std::string());
}
}  // namespace

std::string RunStatus::name() const {
  switch (code) {
    case Code::kComplete: return "complete";
    case Code::kIntegratorFailure: return "integrator_failure";
    case Code::kNonFinite: return "non_finite";
    case Code::kTimeout: return "timeout";
    case Code::kEstimatorError: return "estimator_error";
  }
  return "unknown";
}

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& header)
    : path_(path), out_(path), columns_(header.size()) {
  if (!out_) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  errno = 0;
  for (std::size_t i = 0; i < header.size(); ++i) out_ << (i ? "," : "") << header[i];
  out_ << "\n";
}

void CsvWriter::Row(const double* v, std::size_t n) {
  if (n != columns_) throw std::logic_error("CsvWriter: row width differs from header");
  char buf[32];
  for (std::size_t i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, "%.17g", v[i]);
    if (i) out_ << ',';
    out_ << buf;
  }
  out_ << '\n';
}

void CsvWriter::Close() {
  out_.close();
  if (!out_) throw std::runtime_error(WriteFailure(path_));
}

namespace {
namespace fs = std::filesystem;

std::string TempName(const std::string& path) { return path + ".tmp-" + std::to_string(::getpid()); }

// Renames tmp over path; on failure removes tmp and throws naming path.
void RenameInto(const std::string& tmp, const std::string& path) {
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write " + path + ": " + std::strerror(err));
  }
}

std::uint32_t Crc32(const unsigned char* data, std::size_t n, std::uint32_t crc = 0) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) crc = table[(crc ^ data[i]) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

void Put16(std::string& s, std::uint16_t v) { s.push_back(char(v & 0xFF)); s.push_back(char(v >> 8)); }
void Put32(std::string& s, std::uint32_t v) { for (int i = 0; i < 4; ++i) s.push_back(char((v >> (8 * i)) & 0xFF)); }

// The .npy v1.0 file for one array.
std::string NpyBytes(const NpyArray& a) {
  std::string shape = "(";
  for (std::size_t i = 0; i < a.shape.size(); ++i) shape += std::to_string(a.shape[i]) + (a.shape.size() == 1 ? "," : (i + 1 < a.shape.size() ? ", " : ""));
  shape += ")";
  std::string header = std::string("{'descr': '") + (a.is_int ? "<i4" : "<f8") +
                       "', 'fortran_order': False, 'shape': " + shape + ", }";
  const std::size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header.push_back('\n');
  std::string out("\x93NUMPY\x01\x00", 8);
  Put16(out, static_cast<std::uint16_t>(header.size()));
  out += header;
  std::size_t count = 1;
  for (auto d : a.shape) count *= d;
  const std::size_t have = a.is_int ? a.i32.size() : a.f64.size();
  if (have != count) throw std::logic_error("NpyArray '" + a.name + "': data size differs from shape");
  const char* p = a.is_int ? reinterpret_cast<const char*>(a.i32.data()) : reinterpret_cast<const char*>(a.f64.data());
  out.append(p, count * (a.is_int ? 4 : 8));
  return out;
}
}  // namespace

namespace {
// The archive into file `tmp` (named `path` in messages); removes tmp and throws on failure.
void WriteNpzTo(const std::string& tmp, const std::string& path, const std::vector<NpyArray>& arrays) {
  std::ofstream out(tmp, std::ios::binary);
  if (!out) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  errno = 0;
  struct Cleanup {
    const std::string& f;
    bool armed = true;
    ~Cleanup() { if (armed) std::remove(f.c_str()); }
  } cleanup{tmp};
  std::string central;
  std::uint32_t offset = 0;
  for (const auto& a : arrays) {
    const std::string data = NpyBytes(a);
    if (data.size() >= 0xFFFFFFFFull || offset + data.size() >= 0xFFFFFFFFull)
      throw std::runtime_error("WriteNpz: archive over 4 GiB is not supported: " + path);
    const std::string name = a.name + ".npy";
    const std::uint32_t crc = Crc32(reinterpret_cast<const unsigned char*>(data.data()), data.size());
    std::string local;
    Put32(local, 0x04034b50); Put16(local, 20); Put16(local, 0); Put16(local, 0);  // stored
    Put16(local, 0); Put16(local, 0x21);  // fixed DOS time/date (1980-01-01): byte-reproducible
    Put32(local, crc); Put32(local, std::uint32_t(data.size())); Put32(local, std::uint32_t(data.size()));
    Put16(local, std::uint16_t(name.size())); Put16(local, 0);
    local += name;
    out.write(local.data(), std::streamsize(local.size()));
    out.write(data.data(), std::streamsize(data.size()));
    Put32(central, 0x02014b50); Put16(central, 20); Put16(central, 20); Put16(central, 0); Put16(central, 0);
    Put16(central, 0); Put16(central, 0x21);
    Put32(central, crc); Put32(central, std::uint32_t(data.size())); Put32(central, std::uint32_t(data.size()));
    Put16(central, std::uint16_t(name.size())); Put16(central, 0); Put16(central, 0); Put16(central, 0);
    Put16(central, 0); Put32(central, 0); Put32(central, offset);
    central += name;
    offset += std::uint32_t(local.size() + data.size());
  }
  std::string end;
  Put32(end, 0x06054b50); Put16(end, 0); Put16(end, 0);
  Put16(end, std::uint16_t(arrays.size())); Put16(end, std::uint16_t(arrays.size()));
  Put32(end, std::uint32_t(central.size())); Put32(end, offset); Put16(end, 0);
  out.write(central.data(), std::streamsize(central.size()));
  out.write(end.data(), std::streamsize(end.size()));
  out.close();
  if (!out) throw std::runtime_error(WriteFailure(path));
  cleanup.armed = false;
}
}  // namespace

void WriteNpz(const std::string& path, const std::vector<NpyArray>& arrays) {
  const std::string tmp = TempName(path);
  WriteNpzTo(tmp, path, arrays);
  RenameInto(tmp, path);
}

void WriteJson(const std::string& path, const nlohmann::json& j) { WriteText(path, j.dump(2) + "\n"); }

nlohmann::json ToJson(const RunStatus& s) {
  return {{"status", s.name()}, {"solver_flag", s.solver_flag}, {"message", s.message}, {"t_reached", s.t_reached}};
}

void WriteText(const std::string& path, const std::string& text) {
  const std::string tmp = TempName(path);
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
    errno = 0;
    out << text;
    out.close();
    if (!out) {
      const std::string why = WriteFailure(path);
      std::remove(tmp.c_str());
      throw std::runtime_error(why);
    }
  }
  RenameInto(tmp, path);
}

namespace {
// The final folder's path without a trailing separator ("out/shot/" and "out/shot" are one folder).
fs::path FinalPath(const std::string& dir) {
  fs::path p = fs::path(dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  if (p.empty() || p == "." || p == "..") p = fs::absolute(p).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  return p;
}

// Removes the temporary folders of earlier runs into `final` that were killed: "<final>.incomplete-
// <pid>-<k>" and "<final>.replaced-<pid>" whose process no longer exists. They hold only what
// netcatch wrote (a folder that is not netcatch's is never moved there).
void RemoveStale(const fs::path& final) {
  std::error_code ec;
  const fs::path parent = final.parent_path().empty() ? fs::path(".") : final.parent_path();
  const std::string name = final.filename().string();
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string n = e.path().filename().string();
    for (const std::string tag : {".incomplete-", ".replaced-"}) {
      if (n.size() <= name.size() + tag.size() || n.compare(0, name.size() + tag.size(), name + tag) != 0) continue;
      const std::string rest = n.substr(name.size() + tag.size());
      const std::size_t digits = rest.find_first_not_of("0123456789");
      if (digits == 0) continue;
      const long pid = std::strtol(rest.substr(0, digits).c_str(), nullptr, 10);
      if (pid <= 0 || pid == ::getpid() || ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
      std::error_code ec2;
      fs::remove_all(e.path(), ec2);
    }
  }
}
}  // namespace

std::string StagedDir::RefusalReason(const std::string& final_dir) {
  std::error_code ec;
  const fs::path p = FinalPath(final_dir);
  if (!fs::exists(p, ec)) {
    // Its nearest existing ancestor must be a folder (the rest is created), or nothing can be
    // written: say so before the run, not after it.
    fs::path up = p.parent_path();
    while (!up.empty() && !fs::exists(up, ec)) up = up.parent_path();
    if (up.empty() || fs::is_directory(up, ec)) return "";
    std::string why = "'";
    why.append(final_dir).append("' cannot be created: '").append(up.string()).append("' is not a folder");
    return why;
  }
  if (!fs::is_directory(p, ec)) return "'" + final_dir + "' exists and is not a folder";
  if (fs::is_empty(p, ec) || fs::exists(p / "config.resolved.yaml", ec)) return "";
  return "'" + final_dir + "' is a folder that is neither empty nor a netcatch output folder (it has no "
         "config.resolved.yaml); a run replaces its --out folder whole: give a new or empty folder";
}

StagedDir::StagedDir(const std::string& final_dir) : final_(FinalPath(final_dir).string()) {
  static std::atomic<int> counter{0};
  const fs::path f(final_);
  std::error_code ec;
  if (!f.parent_path().empty()) fs::create_directories(f.parent_path(), ec);
  if (ec) throw std::runtime_error("cannot create the folder " + f.parent_path().string() + ": " + ec.message());
  RemoveStale(f);
  tmp_ = final_ + ".incomplete-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  if (!fs::create_directory(tmp_, ec) || ec)
    throw std::runtime_error("cannot create the folder " + tmp_ + " (beside --out " + final_ + "): " +
                             (ec ? ec.message() : std::string("it exists")));
}

StagedDir::~StagedDir() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(tmp_, ec);  // best effort: a folder named *.incomplete-* is never taken for a result
}

void StagedDir::Commit() {
  if (committed_) throw std::logic_error("StagedDir::Commit called twice for " + final_);
  std::error_code ec;
  if (!fs::exists(final_, ec)) {
    if (std::rename(tmp_.c_str(), final_.c_str()) != 0)
      throw std::runtime_error("cannot move " + tmp_ + " to " + final_ + ": " + std::strerror(errno));
    committed_ = true;
    return;
  }
  const std::string why = RefusalReason(final_);
  if (!why.empty()) throw std::runtime_error("--out: " + why);
  // Swap the two folders in one step: the final name holds the old run or the new one, whole.
  if (::renameat2(AT_FDCWD, tmp_.c_str(), AT_FDCWD, final_.c_str(), RENAME_EXCHANGE) != 0) {
    const int err = errno;
    if (err != EINVAL && err != ENOSYS)
      throw std::runtime_error("cannot replace " + final_ + " by " + tmp_ + ": " + std::strerror(err));
    // A file system without RENAME_EXCHANGE: move the old folder aside first. A kill between the
    // two renames leaves the final name absent (never half-written); the old run sits in *.replaced-*.
    const std::string aside = final_ + ".replaced-" + std::to_string(::getpid());
    if (std::rename(final_.c_str(), aside.c_str()) != 0)
      throw std::runtime_error("cannot move " + final_ + " aside: " + std::strerror(errno));
    if (std::rename(tmp_.c_str(), final_.c_str()) != 0)
      throw std::runtime_error("cannot move " + tmp_ + " to " + final_ + ": " + std::strerror(errno));
    committed_ = true;
    fs::remove_all(aside, ec);
    return;
  }
  committed_ = true;
  fs::remove_all(tmp_, ec);  // now the previous run's folder
}

namespace {
void PutBE32(std::string& s, std::uint32_t v) {
  for (int i = 3; i >= 0; --i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
// A PNG chunk: length, type, data, CRC-32 of type + data (ISO/IEC 15948 5.3).
void PutChunk(std::string& png, const char type[5], const std::string& data) {
  PutBE32(png, static_cast<std::uint32_t>(data.size()));
  const std::size_t start = png.size();
  png.append(type, 4);
  png += data;
  PutBE32(png, Crc32(reinterpret_cast<const unsigned char*>(png.data() + start), png.size() - start));
}
}  // namespace

void WritePng(const std::string& path, int width, int height, int channels, const unsigned char* data,
              std::size_t stride) {
  if (width <= 0 || height <= 0 || width > (1 << 24) || height > (1 << 24))
    throw std::invalid_argument("WritePng " + path + ": image size " + std::to_string(width) + " x " +
                                std::to_string(height) + " out of range");
  if (channels != 1 && channels != 3 && channels != 4)
    throw std::invalid_argument("WritePng " + path + ": " + std::to_string(channels) +
                                " channels (expected 1, 3 or 4)");
  const std::size_t row = static_cast<std::size_t>(width) * static_cast<std::size_t>(channels);
  if (stride == 0) stride = row;
  if (stride < row) throw std::invalid_argument("WritePng " + path + ": stride shorter than a row");
  // The filtered image: each row is its filter type byte (0, none) and its pixels.
  std::string raw;
  raw.reserve((row + 1) * static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y) {
    raw.push_back('\0');
    raw.append(reinterpret_cast<const char*>(data + static_cast<std::size_t>(y) * stride), row);
  }
  uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
  std::string packed(packed_size, '\0');
  if (compress2(reinterpret_cast<Bytef*>(packed.data()), &packed_size, reinterpret_cast<const Bytef*>(raw.data()),
                static_cast<uLong>(raw.size()), 6) != Z_OK)
    throw std::runtime_error("cannot write " + path + ": zlib compression failed");
  packed.resize(packed_size);
  std::string ihdr;
  PutBE32(ihdr, static_cast<std::uint32_t>(width));
  PutBE32(ihdr, static_cast<std::uint32_t>(height));
  const char colour_type = channels == 1 ? 0 : channels == 3 ? 2 : 6;
  ihdr += std::string{'\x08', colour_type, '\0', '\0', '\0'};  // bit depth 8, deflate, filter 0, no interlace
  std::string png("\x89PNG\r\n\x1a\n", 8);
  PutChunk(png, "IHDR", ihdr);
  PutChunk(png, "IDAT", packed);
  PutChunk(png, "IEND", "");
  WriteText(path, png);
}

}  // namespace netcatch
