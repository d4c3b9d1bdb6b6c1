#include "container/AwcFile.h"

#include "container/ByteStream.h"
#include "container/Crc32.h"
#include "container/FileSystem.h"
#include "container/FormatConstants.h"
#include "awc/Decoder.h"
#include "awc/Error.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sys/stat.h>
#include <unistd.h>

namespace awc {
namespace {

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


bool readFileStart(const std::string& path, uint8_t* out, size_t n) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return false;
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  const bool ok = std::fread(out, 1, n, f) == n;
  std::fclose(f);
  return ok;
}

bool looksLikeAwcFile(const std::string& path) {
  uint8_t head[8];
  return readFileStart(path, head, 8) && std::memcmp(head, kFileMagic, 8) == 0;
}

// ---------------------------------------------------------------- writer

AwcFileWriter::AwcFileWriter(const std::string& path, uint8_t headerFlags) : path_(path) {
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
  std::memcpy(head, kFileMagic, 8);
  head[8] = uint8_t(kFormatMajor), head[9] = uint8_t(kFormatMajor >> 8);
  head[10] = uint8_t(kFormatMinor), head[11] = uint8_t(kFormatMinor >> 8);
  head[12] = headerFlags;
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

uint64_t AwcFileWriter::writeRaw(const uint8_t* p, size_t n) {
  if (!file_) throw Error(path_ + ": writer already finished");
  const uint64_t at = offset_;
  write(p, n);
  return at;
}

void AwcFileWriter::finish(const std::vector<uint8_t>& indexPayload, const char indexTag[4]) {
  const uint64_t indexOffset = writeSection(indexTag, indexPayload);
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

AwcFileReader::AwcFileReader(const std::string& path) : AwcFileReader(path, 0, UINT64_MAX, path) {}

AwcFileReader::AwcFileReader(const std::string& path, uint64_t offset, uint64_t length, const std::string& name)
    : path_(name), base_(offset), length_(length) {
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

int AwcFileReader::seek(uint64_t offset) {
  return std::fseek(file_, long(base_ + offset), SEEK_SET);
}

bool AwcFileReader::readAt(uint64_t offset, void* out, size_t n) {
  // Small frames are served from one read of the frames after them; a
  // large part (a million-vertex geometry stream) is read directly.
  constexpr size_t kWindow = size_t(64) << 10;
  if (n == 0) return offset <= size_;
  if (offset >= windowStart_ && offset - windowStart_ + n <= window_.size()) {
    std::memcpy(out, window_.data() + (offset - windowStart_), n);
    return true;
  }
  if (offset > size_ || n > size_ - offset) return false;
  if (n > kWindow / 4) return seek(offset) == 0 && std::fread(out, 1, n, file_) == n;
  window_.resize(size_t(std::min<uint64_t>(kWindow, size_ - offset)));
  windowStart_ = offset;
  const size_t got = seek(offset) == 0 ? std::fread(window_.data(), 1, window_.size(), file_) : 0;
  window_.resize(got);
  if (got < n) return false;
  std::memcpy(out, window_.data(), n);
  return true;
}

void AwcFileReader::openChecked() {
  const std::string& path = path_;
  std::fseek(file_, 0, SEEK_END);
  const long end = std::ftell(file_);
  const uint64_t fileSize = end > 0 ? uint64_t(end) : 0;
  // An embedded stream (a spatial block) is the range [base_, base_ + length_).
  if (base_ > fileSize) throw Error(path + ": truncated file (the stream starts past the end)");
  size_ = std::min(length_, fileSize - base_);
  if (length_ != UINT64_MAX && size_ != length_) throw Error(path + ": truncated file");
  uint8_t head[16];
  seek(0);
  if (size_ < 16 || std::fread(head, 1, 16, file_) != 16 || std::memcmp(head, kFileMagic, 8) != 0)
    throw Error(path + ": not an AWC file");
  const uint16_t major = uint16_t(head[8] | (head[9] << 8));
  minor_ = uint16_t(head[10] | (head[11] << 8));
  const std::string version = std::to_string(major) + "." + std::to_string(minor_);
  if (major > kFormatMajor)
    throw Error(path + ": written in AWC format version " + version + ", newer than this reader (version " +
                std::to_string(kFormatMajor) + ".0); update AWC to read it");
  // A blocked file holds streams; it is not one (a block claiming to be one
  // would nest without end).
  if (major == kBlockedFormat8 || (major >= 9 && head[12] == kHeaderFlagBlocks))
    throw Error(path + ": a stream of format version " + version + " marked as holding spatial blocks (file corrupted)");
  if (major == 0) throw Error(path + ": not an AWC file (format version 0)");
  if (major < kOldestReadableMajor)
    throw Error(path + ": written in AWC format version " + version + " by an earlier AWC, which this reader (version " +
                std::to_string(kFormatMajor) + ".0) does not read; encode the series again");
  if (head[12] | head[13] | head[14] | head[15])
    throw Error(path + ": file header has unknown flags (file corrupted or written by a newer AWC)");

  // Trailer -> index.
  if (size_ < 16 + 16 + kSectionOverhead) throw Error(path + ": truncated file");
  uint8_t trailer[16];
  seek(size_ - 16);
  if (std::fread(trailer, 1, 16, file_) != 16 || std::memcmp(trailer + 12, kTrailerMagic, 4) != 0)
    throw Error(path + ": truncated or unfinished file (no index trailer)");
  ByteReader tr(trailer, 16, path + ": trailer");
  const uint64_t indexOffset = tr.u64();
  if (tr.u32() != crc32(trailer, 8)) throw Error(path + ": trailer checksum mismatch (file corrupted)");

  // Sections from the start: HEAD, then unknown ones skipped, until STAT.
  std::vector<uint8_t> payload;
  uint64_t at = 16, next = 0, staticOffset = 0;
  readSection(at, "HEAD", payload, &next);
  try {
    header_ = decodeHeader(payload.data(), payload.size(), major);
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
  for (at = next;;) {
    if (at + 12 > size_) throw Error(path + ": truncated file (no STAT section)");
    uint8_t sh[12];
    seek(at);
    if (std::fread(sh, 1, 12, file_) != 12) throw Error(path + ": truncated file");
    ByteReader hr(sh + 4, 8, path);
    const uint64_t len = hr.u64();
    if (std::memcmp(sh, "STAT", 4) == 0) {
      staticOffset = at;
      break;
    }
    if (len > size_ - at - kSectionOverhead) throw Error(path + ": section " + tagText(sh) + " runs past the end");
    at += kSectionOverhead + len;
  }
  if (indexOffset >= size_) throw Error(path + ": index offset outside the file");
  readSection(indexOffset, "INDX", payload);
  indexBytes_ = payload.size();
  try {
    frames_ = decodeIndex(payload.data(), payload.size(), size_, header_, segments_);
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
  // The first STAT follows HEAD (and sections a newer minor version adds);
  // format 5 also names its offset, which must be the same.
  if (major < 5) segments_[0].staticOffset = staticOffset;
  else if (segments_[0].staticOffset != staticOffset)
    throw Error(path + ": section INDX: segment 0's STAT offset does not match the file (file corrupted)");
}

size_t AwcFileReader::segmentOf(size_t frame) const {
  // The first segment starts at frame 0: upper_bound finds one past it.
  const auto after = std::upper_bound(segments_.begin(), segments_.end(), int64_t(frame),
                                      [](int64_t f, const SegmentRecord& s) { return f < s.firstFrame; });
  return size_t(after - segments_.begin()) - 1;
}

AwcFileReader::~AwcFileReader() {
  if (file_) std::fclose(file_);
}

void AwcFileReader::readSection(uint64_t offset, const char tag[4], std::vector<uint8_t>& payload, uint64_t* next) {
  const std::string name = std::string(tag, 4);
  if (offset > size_ || size_ - offset < kSectionOverhead)
    throw Error(path_ + ": section " + name + " is truncated");
  uint8_t sh[12];
  seek(offset);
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

void AwcFileReader::readStaticPart(size_t segment, std::vector<uint8_t>& payload) {
  if (segment >= segments_.size()) throw Error(path_ + ": no segment " + std::to_string(segment));
  readSection(segments_[segment].staticOffset, "STAT", payload);
}

void AwcFileReader::readFramePart(size_t i, uint64_t offset, uint64_t size, uint32_t crc, std::vector<uint8_t>& out,
                                  const std::string& what) {
  if (i >= frames_.size()) throw Error(path_ + ": no frame " + std::to_string(i));
  const FrameRecord& f = frames_[i];
  const std::string at = path_ + ": " + what;
  // The index checked that every part lies inside the payload, and the
  // payload inside the file; the section header is 12 bytes.
  if (offset > f.payloadSize || size > f.payloadSize - offset)
    throw Error(at + " lies outside its frame (file corrupted)");
  out.resize(size_t(size));
  if (!readAt(f.offset + 12 + offset, out.data(), size_t(size))) throw Error(at + " is truncated");
  if (crc32(out.data(), out.size()) != crc) throw Error(at + ": checksum mismatch (file corrupted)");
}

void AwcFileReader::checkFrameSection(size_t i) {
  if (i >= frames_.size()) throw Error(path_ + ": no frame " + std::to_string(i));
  const FrameRecord& f = frames_[i];
  const std::string name = "section FRAM of " + describeStep(int64_t(i), f.time);
  uint8_t head[12], tail[4];
  if (!readAt(f.offset, head, 12) || !readAt(f.offset + 12 + f.payloadSize, tail, 4))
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
