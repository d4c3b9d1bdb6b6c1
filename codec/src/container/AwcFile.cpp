#include "container/AwcFile.h"

#include "container/ByteStream.h"
#include "container/Crc32.h"
#include "container/FormatConstants.h"
#include "awc/Decoder.h"
#include "awc/Error.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <dirent.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

namespace awc {
namespace {

const uint8_t kMagic[8] = {0x89, 'A', 'W', 'C', '\r', '\n', 0x1a, '\n'};
const char kTrailerMagic[4] = {'A', 'W', 'C', 'E'};
constexpr size_t kSectionOverhead = 4 + 8 + 4;  // tag, length, crc

// A section tag as messages show it: the four letters when they are
// printable, else hex (a corrupted tag must not put raw bytes on a terminal).
std::string tagText(const uint8_t* t) {
  bool printable = true;
  for (int k = 0; k < 4; ++k) printable = printable && t[k] >= 0x20 && t[k] < 0x7f && t[k] != '\'';
  if (printable) return "'" + std::string(reinterpret_cast<const char*>(t), 4) + "'";
  char hex[16];
  std::snprintf(hex, sizeof hex, "0x%02x%02x%02x%02x", t[0], t[1], t[2], t[3]);
  return hex;
}

} // namespace

std::vector<uint8_t> encodeHeader(const SequenceHeader& h) {
  ByteWriter w;
  const EncoderOptions& o = h.options;
  // Format 4: the major version again, under HEAD's CRC (the file header
  // has none): a version byte changed in the file header is refused
  // instead of selecting another layout.
  w.u16(kFormatMajor);
  w.u64(h.numPoints);
  w.u64(h.numCells);
  w.u8(uint8_t(o.rateMode));
  w.f64(o.bitsPerVertex);
  w.f64(o.targetError);
  w.u8(uint8_t(o.frameMode));
  w.u32(uint32_t(o.keyframeInterval));
  w.f64(o.referenceBitsPerVertex);
  w.u8(uint8_t(o.transform.weights));
  w.f64(o.transform.epsilonW);
  w.f64(o.transform.sigmaW);
  w.f64(o.transform.maxStencilMass);
  w.u8(uint8_t(o.transform.normalization));
  w.u32(uint32_t(o.parametricBits));
  w.u8(uint8_t(o.contexts));
  w.u32(uint32_t(o.truncationPoints));
  w.u32(uint32_t(o.hierarchy.baseVerticesPerComponent));
  w.f64(o.hierarchy.edgeLengthCapFactor);
  w.f64(o.hierarchy.maxNormalTurn);
  w.f64(o.hierarchy.minTriangleQuality);
  w.f64(o.hierarchy.boundaryCornerAngle);
  for (int k = 0; k < 3; ++k) w.f64(h.boundsMin[k]);
  for (int k = 0; k < 3; ++k) w.f64(h.boundsMax[k]);
  w.f64(h.diagonal);
  w.u32(h.numBlocks);
  w.varint(h.fields.size());
  for (const FieldInfo& f : h.fields) {
    w.string(f.name);
    w.u8(uint8_t(f.association));
    w.u8(uint8_t(f.type));
    w.varint(uint64_t(f.components));
    w.u8(uint8_t(f.coding.mode));
    w.f64(f.coding.target);
  }
  return std::move(w.bytes());
}

SequenceHeader decodeHeader(const uint8_t* data, size_t size, uint16_t major) {
  // Fields a newer minor version appends after these are ignored.
  ByteReader r(data, size, "section HEAD");
  SequenceHeader h;
  h.major = major;
  EncoderOptions& o = h.options;
  if (major >= 4) {
    const uint16_t inHead = r.u16();
    if (inHead != major)
      throw Error("section HEAD does not match the format version " + std::to_string(major) +
                  " of the file header (file corrupted)");
  }
  h.numPoints = r.u64();
  h.numCells = r.u64();
  if (h.numPoints == 0 || h.numPoints > (1ull << 30) || h.numCells > (1ull << 32))
    throw Error("section HEAD: implausible point or cell count");
  const uint8_t rate = r.u8();
  if (rate > 3) throw Error("section HEAD: unknown rate mode");
  o.rateMode = RateMode(rate);
  o.bitsPerVertex = r.finite("bits per vertex");
  o.targetError = r.finite("target error");
  const uint8_t mode = r.u8();
  if (mode > 1) throw Error("section HEAD: unknown frame mode");
  o.frameMode = FrameMode(mode);
  const uint32_t keyframeInterval = r.u32();
  if (keyframeInterval < 1 || keyframeInterval > uint32_t(INT32_MAX))
    throw Error("section HEAD: keyframe interval " + std::to_string(keyframeInterval) + " out of range");
  o.keyframeInterval = int32_t(keyframeInterval);
  o.referenceBitsPerVertex = r.finite("reference bits per vertex");
  const uint8_t weights = r.u8();
  if (weights > 1) throw Error("section HEAD: unknown predictor weights");
  if (major < 4) {
    o.transform = format3TransformOptions(PredictorWeights(weights));
  } else {
    o.transform.weights = PredictorWeights(weights);
    o.transform.epsilonW = r.finite("predictor epsilon");
    o.transform.sigmaW = r.finite("predictor sigma");
    o.transform.maxStencilMass = r.finite("stencil mass cap");
    const uint8_t norm = r.u8();
    if (!(o.transform.epsilonW > 0) || !(o.transform.sigmaW > 0) || !(o.transform.maxStencilMass >= 1))
      throw Error("section HEAD: predictor options out of range (epsilon " + std::to_string(o.transform.epsilonW) +
                  ", sigma " + std::to_string(o.transform.sigmaW) + ", stencil mass cap " +
                  std::to_string(o.transform.maxStencilMass) + ")");
    if (norm > 2) throw Error("section HEAD: unknown detail normalization " + std::to_string(norm));
    o.transform.normalization = TransformOptions::Normalization(norm);
  }
  o.parametricBits = int32_t(r.u32());
  if (o.parametricBits < 8 || o.parametricBits > 30) throw Error("section HEAD: parametric bits out of range");
  const uint8_t ctx = r.u8();
  if (ctx > 2) throw Error("section HEAD: unknown context model");
  o.contexts = ContextModel(ctx);
  const uint32_t truncationPoints = r.u32();
  if (truncationPoints < 1 || truncationPoints > 64)
    throw Error("section HEAD: " + std::to_string(truncationPoints) + " truncation points (1..64)");
  o.truncationPoints = int32_t(truncationPoints);
  o.hierarchy.baseVerticesPerComponent = int32_t(r.u32());
  o.hierarchy.edgeLengthCapFactor = r.finite("hierarchy option");
  o.hierarchy.maxNormalTurn = r.finite("hierarchy option");
  o.hierarchy.minTriangleQuality = r.finite("hierarchy option");
  o.hierarchy.boundaryCornerAngle = r.finite("hierarchy option");
  for (int k = 0; k < 3; ++k) h.boundsMin[k] = r.finite("bounds");
  for (int k = 0; k < 3; ++k) h.boundsMax[k] = r.finite("bounds");
  h.diagonal = r.finite("diagonal");
  if (!(h.diagonal > 0)) throw Error("section HEAD: diagonal " + formatNumber(h.diagonal) + " is not positive");
  h.numBlocks = r.u32();
  if (h.numBlocks != 1)
    throw Error("section HEAD: " + std::to_string(h.numBlocks) +
                " spatial blocks; this reader decodes files with one block");
  const size_t numFields = size_t(r.varint(4096, "array count"));
  for (size_t k = 0; k < numFields; ++k) {
    FieldInfo f;
    f.name = r.string();
    const std::string where = "section HEAD: array " + std::to_string(k) + " (" + quoteName(f.name) + ")";
    const uint8_t assoc = r.u8(), type = r.u8();
    if (assoc > 1 || type > uint8_t(ValueType::Float64)) throw Error(where + ": unknown association or type");
    f.association = Association(assoc);
    f.type = ValueType(type);
    f.components = int32_t(r.varint(1024, "array components"));
    if (f.components < 1 || f.name.empty()) throw Error(where + ": no name or no components");
    const uint8_t mode = r.u8();
    if (mode > uint8_t(FieldMode::BitsPerValue)) throw Error(where + ": unknown coding mode");
    f.coding.mode = FieldMode(mode);
    f.coding.target = r.finite("array target");
    for (const FieldInfo& g : h.fields)
      if (g.name == f.name && g.association == f.association) throw Error(where + ": listed twice");
    h.fields.push_back(std::move(f));
  }
  return h;
}

namespace {

// Truncation-point errors are bounds the reader promises, so the points
// below the stored frame are kept rounded *up* to bfloat16 (the upper half
// of the float32, 0.8 % relative step): a stored bound is never below the
// measured error, and such a point costs 6 instead of 12 bytes.  The last
// point (the whole stored frame, what an error-target encoder aimed at)
// keeps its float32 errors.
uint16_t boundUp(float x) {
  uint32_t b;
  std::memcpy(&b, &x, 4);
  if (x > 0 && (b & 0xffffu) != 0 && (b >> 16) < 0x7f7fu) b += 0x10000u;
  return uint16_t(b >> 16);
}

float fromBound(uint16_t h) {
  const uint32_t b = uint32_t(h) << 16;
  float x;
  std::memcpy(&x, &b, 4);
  return x;
}

} // namespace

std::vector<uint8_t> encodeIndex(const std::vector<FrameRecord>& frames, uint32_t staticChecksum) {
  // Sizes and offsets as varints (offsets relative to the previous frame's),
  // truncation cuts as ascending deltas: the index is read whole at open,
  // and on small meshes its bytes are a visible share of the file.
  ByteWriter w;
  w.varint(frames.size());
  w.u32(staticChecksum);
  uint64_t previousOffset = 0;
  for (const FrameRecord& f : frames) {
    w.f64(f.time);
    w.varint(f.offset - previousOffset);
    previousOffset = f.offset;
    w.varint(f.payloadSize);
    w.varint(f.geometryBytes);
    w.u8(uint8_t(f.type));
    w.varint(uint64_t(f.reference + 1));
    w.f64(f.maxAbs);
    w.f32(f.spread);
    w.varint(f.referenceBytes);
    w.varint(f.table.size());
    uint32_t previousCut = 0;
    for (const TruncationPoint& t : f.table) {
      w.varint(t.bytes - previousCut);
      previousCut = t.bytes;
      if (&t == &f.table.back()) {  // the stored frame's own errors: exact
        w.f32(t.rmse);
        w.f32(t.maxError);
      } else {
        w.u16(boundUp(t.rmse));
        w.u16(boundUp(t.maxError));
      }
    }
    w.u32(f.geometryCrc);
    w.u32(f.coefficientChecksum);
    for (const FieldEntry& e : f.fields) {
      w.u8(uint8_t(e.kind));
      if (e.kind == FieldEntry::Unchanged) continue;
      w.varint(e.size);
      w.u32(e.crc);
      if (!e.lossy()) continue;
      w.f64(e.scale);
      if (e.hierarchical()) w.varint(e.maxQ);
      if (e.kind == FieldEntry::HierarchicalPredicted) w.u8(e.weight);
      w.f32(e.range);
      w.f32(e.bound);  // already rounded up by the encoder
      w.u16(boundUp(e.maxError));
      w.u16(boundUp(e.rmse));
    }
  }
  return std::move(w.bytes());
}

std::vector<FrameRecord> decodeIndex(const uint8_t* data, size_t size, uint64_t fileSize, const SequenceHeader& h,
                                     uint32_t& staticChecksum) {
  ByteReader r(data, size, "section INDX");
  // Each entry takes at least 27 bytes, which bounds the count.
  const size_t n = size_t(r.varint(size / 27 + 1, "frame count"));
  std::vector<FrameRecord> frames(n);
  const bool checksums = h.major >= 4;
  staticChecksum = checksums ? r.u32() : 0;
  uint64_t previousOffset = 0;
  for (size_t i = 0; i < n; ++i) {
    FrameRecord& f = frames[i];
    const std::string where = "section INDX: frame " + std::to_string(i);
    f.time = r.finite("time value");
    const uint64_t delta = r.varint(fileSize, "frame offset");
    if (delta > fileSize - previousOffset) throw Error(where + ": points outside the file");
    f.offset = previousOffset + delta;
    previousOffset = f.offset;
    f.payloadSize = r.varint(fileSize - f.offset, "frame size");
    f.geometryBytes = uint32_t(r.varint(std::min<uint64_t>(f.payloadSize, UINT32_MAX), "geometry size"));
    const uint8_t type = r.u8();
    if (type > 1) throw Error(where + ": unknown frame type");
    f.type = FrameType(type);
    f.reference = int64_t(r.varint(i, "reference")) - 1;
    if ((f.type == FrameType::P) != (f.reference >= 0) || (f.reference >= 0 && size_t(f.reference) != i - 1))
      throw Error(where + ": inconsistent reference");
    f.maxAbs = r.finite("coefficient scale");
    if (f.maxAbs < 0) throw Error(where + ": negative coefficient scale");
    f.spread = r.f32();
    if (!std::isfinite(f.spread) || f.spread < 0) throw Error(where + ": bad frame spread");
    f.referenceBytes = uint32_t(r.varint(f.geometryBytes, "reference cut"));
    // Ascending cuts, the last one the whole stored stream: the encoder
    // writes exactly that, and the budget search relies on it.
    const size_t t = size_t(r.varint(65, "truncation table size"));
    if (t == 0) throw Error(where + ": empty truncation table");
    f.table.resize(t);
    uint32_t cut = 0;
    for (auto& p : f.table) {
      const uint64_t step = r.varint(f.geometryBytes - cut, "truncation cut");
      if (step == 0 && &p != &f.table.front()) throw Error(where + ": truncation cuts not ascending");
      cut += uint32_t(step);
      p.bytes = cut;
      const bool last = &p == &f.table.back();
      p.rmse = last ? r.f32() : fromBound(r.u16());
      p.maxError = last ? r.f32() : fromBound(r.u16());
      if (!std::isfinite(p.rmse) || !std::isfinite(p.maxError) || p.rmse < 0 || p.maxError < 0)
        throw Error(where + ": bad truncation table");
    }
    if (f.table.back().bytes != f.geometryBytes) throw Error(where + ": truncation table does not end at the stored size");
    f.geometryCrc = r.u32();
    if (checksums) f.coefficientChecksum = r.u32();
    uint64_t fieldBytes = 0;
    f.fields.resize(h.fields.size());
    for (size_t k = 0; k < h.fields.size(); ++k) {
      FieldEntry& e = f.fields[k];
      const FieldInfo& info = h.fields[k];
      const std::string at = where + ", array " + quoteName(info.name);
      const uint8_t kind = r.u8();
      if (kind > FieldEntry::HierarchicalPredicted) throw Error(at + ": unknown entry kind");
      e.kind = FieldEntry::Kind(kind);
      if (i == 0 && (e.kind == FieldEntry::Unchanged || e.predicted()))
        throw Error(at + ": the first frame refers to an earlier one");
      if (e.lossy() && (!isFloatingPoint(info.type) || e.pointKind() != (info.association == Association::Point)))
        throw Error(at + ": entry kind does not fit the array");
      if (e.lossy() && info.coding.mode == FieldMode::Lossless) throw Error(at + ": lossy entry for a lossless array");
      if (e.kind == FieldEntry::Unchanged) continue;
      e.size = uint32_t(r.varint(std::min<uint64_t>(f.payloadSize, UINT32_MAX), "array size"));
      fieldBytes += e.size;
      e.crc = r.u32();
      if (!e.lossy()) continue;
      e.scale = r.finite("array scale");
      if (e.hierarchical()) e.maxQ = r.varint(uint64_t(1) << 52, "array quantizer range");
      if (e.kind == FieldEntry::HierarchicalPredicted) {
        e.weight = r.u8();
        if (e.weight > format::kTemporalWeightOne) throw Error(at + ": bad temporal weight");
      }
      e.range = r.f32();
      e.bound = r.f32();
      e.maxError = fromBound(r.u16());
      e.rmse = fromBound(r.u16());
      for (float v : {e.range, e.bound, e.maxError, e.rmse})
        if (!std::isfinite(v) || v < 0) throw Error(at + ": bad error bound");
      if (e.scale < 0 || (!e.wavelet() && !(e.scale > 0))) throw Error(at + ": bad scale");
    }
    if (uint64_t(f.geometryBytes) + fieldBytes != f.payloadSize)
      throw Error(where + ": array sizes do not add up to the frame's size");
    if (i > 0 && !(f.time > frames[i - 1].time)) throw Error(where + ": time values not increasing");
  }
  if (r.remaining() != 0) throw Error("section INDX: trailing bytes");
  return frames;
}

namespace {

// "a directory", "a FIFO", ...: what a non-regular path is, for messages.
const char* kindOf(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISSOCK(m)) return "a socket";
  if (S_ISCHR(m) || S_ISBLK(m)) return "a device";
  return "not a regular file";
}

// Opening a FIFO for reading blocks until someone writes to it, so paths
// are checked before they are opened; only regular files are read.
void requireRegularFile(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) throw Error(path + ": cannot open (" + std::strerror(errno) + ")");
  if (!S_ISREG(st.st_mode))
    throw Error(path + ": is " + std::string(kindOf(st.st_mode)) + ", not an AWC file (AWC reads regular files only)");
}

// Where a write to `path` goes: through a symlink to its target, so the
// link stays a link.
std::string resolveTarget(const std::string& path) {
  std::string target = path;
  for (int hops = 0; hops < 40; ++hops) {
    struct stat st;
    if (::lstat(target.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return target;
    std::vector<char> buffer(size_t(st.st_size > 0 ? st.st_size : 4096) + 1);
    const ssize_t n = ::readlink(target.c_str(), buffer.data(), buffer.size() - 1);
    if (n < 0) throw Error(path + ": cannot follow the symbolic link (" + std::strerror(errno) + ")");
    const std::string link(buffer.data(), size_t(n));
    const size_t slash = target.find_last_of('/');
    target = link[0] == '/' || slash == std::string::npos ? link : target.substr(0, slash + 1) + link;
  }
  throw Error(path + ": too many levels of symbolic links");
}

// Temporary files of writers that were killed (their process is gone):
// "NAME.tmp.PID" beside the target.
void removeStaleTemporaries(const std::string& target) {
  const size_t slash = target.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : target.substr(0, slash == 0 ? 1 : slash);
  const std::string prefix = (slash == std::string::npos ? target : target.substr(slash + 1)) + ".tmp.";
  DIR* d = ::opendir(dir.c_str());
  if (!d) return;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const pid_t pid = pid_t(std::stol(digits));
    if (pid == ::getpid() || ::kill(pid, 0) == 0 || errno != ESRCH) continue;
    std::remove((dir + "/" + name).c_str());
  }
  ::closedir(d);
}

} // namespace

bool looksLikeAwcFile(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return false;
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  uint8_t head[8];
  const bool ok = std::fread(head, 1, 8, f) == 8 && std::memcmp(head, kMagic, 8) == 0;
  std::fclose(f);
  return ok;
}

// ---------------------------------------------------------------- writer

AwcFileWriter::AwcFileWriter(const std::string& path) : path_(path) {
  // Overwriting keeps what the user made of the file: a symlink stays a
  // link (the write goes to its target) and the target keeps its mode.
  target_ = resolveTarget(path);
  struct stat st;
  if (::stat(target_.c_str(), &st) == 0) {
    if (!S_ISREG(st.st_mode))
      throw Error(path + ": is " + std::string(kindOf(st.st_mode)) + "; an .awc file can only replace a regular file");
    keepMode_ = true;
    mode_ = st.st_mode & 07777;
  }
  removeStaleTemporaries(target_);
  temp_ = target_ + ".tmp." + std::to_string(::getpid());
  file_ = std::fopen(temp_.c_str(), "wb");
  if (!file_) throw Error(path + ": cannot create (" + std::strerror(errno) + ")");
  uint8_t head[16] = {};
  std::memcpy(head, kMagic, 8);
  head[8] = uint8_t(kFormatMajor), head[9] = uint8_t(kFormatMajor >> 8);
  head[10] = uint8_t(kFormatMinor), head[11] = uint8_t(kFormatMinor >> 8);
  try {
    write(head, 16);
  } catch (...) {
    std::fclose(file_);
    std::remove(temp_.c_str());
    file_ = nullptr;
    throw;
  }
}

AwcFileWriter::~AwcFileWriter() {
  if (file_) {
    std::fclose(file_);
    std::remove(temp_.c_str());
  }
}

void AwcFileWriter::write(const uint8_t* p, size_t n) {
  if (n && std::fwrite(p, 1, n, file_) != n) throw Error(path_ + ": write failed (" + std::strerror(errno) + ")");
  offset_ += n;
}

uint64_t AwcFileWriter::writeSection(const char tag[4], const std::vector<uint8_t>& payload) {
  if (!file_) throw Error(path_ + ": writer already finished");
  const uint64_t at = offset_;
  ByteWriter w;
  w.raw(reinterpret_cast<const uint8_t*>(tag), 4);
  w.u64(payload.size());
  write(w.bytes().data(), w.bytes().size());
  write(payload.data(), payload.size());
  ByteWriter c;
  c.u32(crc32(payload.data(), payload.size()));
  write(c.bytes().data(), 4);
  return at;
}

void AwcFileWriter::finish(const std::vector<uint8_t>& indexPayload) {
  const uint64_t indexOffset = writeSection("INDX", indexPayload);
  ByteWriter t;
  t.u64(indexOffset);
  t.u32(crc32(t.bytes().data(), 8));
  t.raw(reinterpret_cast<const uint8_t*>(kTrailerMagic), 4);
  write(t.bytes().data(), t.bytes().size());
  const bool ok = std::fflush(file_) == 0 && ::fsync(::fileno(file_)) == 0 &&
                  (!keepMode_ || ::fchmod(::fileno(file_), mode_) == 0);
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!ok || !closed || std::rename(temp_.c_str(), target_.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(temp_.c_str());
    throw Error(path_ + ": cannot finish writing (" + why + ")");
  }
}

// ---------------------------------------------------------------- reader

AwcFileReader::AwcFileReader(const std::string& path) : path_(path) {
  requireRegularFile(path);
  file_ = std::fopen(path.c_str(), "rb");
  if (!file_) throw Error(path + ": cannot open (" + std::strerror(errno) + ")");
  // A constructor that throws runs no destructor: close the file here.
  try {
    openChecked();
  } catch (...) {
    std::fclose(file_);
    file_ = nullptr;
    throw;
  }
}

void AwcFileReader::openChecked() {
  const std::string& path = path_;
  std::fseek(file_, 0, SEEK_END);
  const long end = std::ftell(file_);
  size_ = end > 0 ? uint64_t(end) : 0;
  uint8_t head[16];
  std::fseek(file_, 0, SEEK_SET);
  if (size_ < 16 || std::fread(head, 1, 16, file_) != 16 || std::memcmp(head, kMagic, 8) != 0)
    throw Error(path + ": not an AWC file");
  const uint16_t major = uint16_t(head[8] | (head[9] << 8));
  minor_ = uint16_t(head[10] | (head[11] << 8));
  const std::string version = std::to_string(major) + "." + std::to_string(minor_);
  if (major > kFormatMajor)
    throw Error(path + ": written in AWC format version " + version + ", newer than this reader (version " +
                std::to_string(kFormatMajor) + "." + std::to_string(kFormatMinor) + "); update AWC to read it");
  if (major == 0) throw Error(path + ": not an AWC file (format version 0)");
  if (major < kOldestReadableMajor)
    throw Error(path + ": written in AWC format version " + version + " by an earlier AWC, which this reader (version " +
                std::to_string(kFormatMajor) + "." + std::to_string(kFormatMinor) +
                ") does not read; encode the series again");
  if (head[12] | head[13] | head[14] | head[15])
    throw Error(path + ": file header has unknown flags (file corrupted or written by a newer AWC)");

  // Trailer -> index.
  if (size_ < 16 + 16 + kSectionOverhead) throw Error(path + ": truncated file");
  uint8_t trailer[16];
  std::fseek(file_, long(size_ - 16), SEEK_SET);
  if (std::fread(trailer, 1, 16, file_) != 16 || std::memcmp(trailer + 12, kTrailerMagic, 4) != 0)
    throw Error(path + ": truncated or unfinished file (no index trailer)");
  ByteReader tr(trailer, 16, path + ": trailer");
  const uint64_t indexOffset = tr.u64();
  if (tr.u32() != crc32(trailer, 8)) throw Error(path + ": trailer checksum mismatch (file corrupted)");

  // Sections from the start: HEAD, then unknown ones skipped, until STAT.
  std::vector<uint8_t> payload;
  uint64_t at = 16, next = 0;
  readSection(at, "HEAD", payload, &next);
  try {
    header_ = decodeHeader(payload.data(), payload.size(), major);
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
  for (at = next;;) {
    if (at + 12 > size_) throw Error(path + ": truncated file (no STAT section)");
    uint8_t sh[12];
    std::fseek(file_, long(at), SEEK_SET);
    if (std::fread(sh, 1, 12, file_) != 12) throw Error(path + ": truncated file");
    ByteReader hr(sh + 4, 8, path);
    const uint64_t len = hr.u64();
    if (std::memcmp(sh, "STAT", 4) == 0) {
      staticOffset_ = at;
      break;
    }
    if (len > size_ - at - kSectionOverhead) throw Error(path + ": section " + tagText(sh) + " runs past the end");
    at += kSectionOverhead + len;
  }
  if (indexOffset >= size_) throw Error(path + ": index offset outside the file");
  readSection(indexOffset, "INDX", payload);
  try {
    frames_ = decodeIndex(payload.data(), payload.size(), size_, header_, staticChecksum_);
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
}

AwcFileReader::~AwcFileReader() {
  if (file_) std::fclose(file_);
}

void AwcFileReader::readSection(uint64_t offset, const char tag[4], std::vector<uint8_t>& payload, uint64_t* next) {
  const std::string name = std::string(tag, 4);
  if (offset > size_ || size_ - offset < kSectionOverhead)
    throw Error(path_ + ": section " + name + " is truncated");
  uint8_t sh[12];
  std::fseek(file_, long(offset), SEEK_SET);
  if (std::fread(sh, 1, 12, file_) != 12) throw Error(path_ + ": section " + name + " is truncated");
  if (std::memcmp(sh, tag, 4) != 0)
    throw Error(path_ + ": expected section " + name + " at offset " + std::to_string(offset) + ", found " +
                tagText(sh) + " (file corrupted)");
  ByteReader hr(sh + 4, 8, path_);
  const uint64_t len = hr.u64();
  if (len > size_ - offset - kSectionOverhead) throw Error(path_ + ": section " + name + " is truncated");
  payload.resize(size_t(len));
  uint8_t crc[4];
  if ((len && std::fread(payload.data(), 1, size_t(len), file_) != len) || std::fread(crc, 1, 4, file_) != 4)
    throw Error(path_ + ": section " + name + " is truncated");
  ByteReader cr(crc, 4, path_);
  if (cr.u32() != crc32(payload.data(), payload.size()))
    throw Error(path_ + ": section " + name + " checksum mismatch (file corrupted)");
  if (next) *next = offset + kSectionOverhead + len;
}

const std::vector<uint8_t>& AwcFileReader::staticPart() {
  if (!staticRead_) {
    readSection(staticOffset_, "STAT", static_);
    staticRead_ = true;
  }
  return static_;
}

void AwcFileReader::readFramePart(size_t i, uint64_t offset, uint64_t size, uint32_t crc, std::vector<uint8_t>& out,
                                  const std::string& what) {
  if (i >= frames_.size()) throw Error(path_ + ": no frame " + std::to_string(i));
  const FrameRecord& f = frames_[i];
  // `what` may already name the file (the decoder's messages for arrays do).
  const std::string at = what.rfind(path_ + ": ", 0) == 0 ? what : path_ + ": " + what;
  // The index checked that every part lies inside the payload, and the
  // payload inside the file; the section header is 12 bytes.
  if (offset > f.payloadSize || size > f.payloadSize - offset)
    throw Error(at + " lies outside its frame (file corrupted)");
  out.resize(size_t(size));
  if (std::fseek(file_, long(f.offset + 12 + offset), SEEK_SET) != 0 ||
      (size && std::fread(out.data(), 1, size_t(size), file_) != size))
    throw Error(at + " is truncated");
  if (crc32(out.data(), out.size()) != crc) throw Error(at + ": checksum mismatch (file corrupted)");
}

void AwcFileReader::checkFrameSection(size_t i) {
  if (i >= frames_.size()) throw Error(path_ + ": no frame " + std::to_string(i));
  const FrameRecord& f = frames_[i];
  const std::string name = "section FRAM of " + describeStep(int64_t(i), f.time);
  uint8_t head[12], tail[4];
  if (std::fseek(file_, long(f.offset), SEEK_SET) != 0 || std::fread(head, 1, 12, file_) != 12 ||
      std::fseek(file_, long(f.offset + 12 + f.payloadSize), SEEK_SET) != 0 || std::fread(tail, 1, 4, file_) != 4)
    throw Error(path_ + ": " + name + " is truncated");
  ByteReader h(head + 4, 8, path_), t(tail, 4, path_);
  if (std::memcmp(head, "FRAM", 4) != 0 || h.u64() != f.payloadSize)
    throw Error(path_ + ": " + name + " does not match the index (file corrupted)");
  uint32_t crc = f.geometryCrc;
  for (const FieldEntry& e : f.fields) crc = crc32Combine(crc, e.crc, e.size);
  if (t.u32() != crc) throw Error(path_ + ": " + name + ": checksum does not match the index (file corrupted)");
}

void AwcFileReader::readFrame(size_t i, std::vector<uint8_t>& payload) {
  if (i >= frames_.size()) throw Error(path_ + ": no frame " + std::to_string(i));
  readSection(frames_[i].offset, "FRAM", payload);
  if (payload.size() != frames_[i].payloadSize)
    throw Error(path_ + ": section FRAM of " + describeStep(int64_t(i), frames_[i].time) +
                " does not match the index (file corrupted)");
}

} // namespace awc
