#include "vtkAWCBlocksOnRanks.h"

#include "awc/Error.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <iterator>

namespace awc_vtk {

namespace {

enum Kind : uint8_t { Opening = 1, Frame = 2 };

void put(std::vector<char>& out, const void* p, size_t n) {
  const char* c = static_cast<const char*>(p);
  out.insert(out.end(), c, c + n);
}

void putEntry(std::vector<char>& out, uint8_t kind, uint32_t block, const std::vector<uint8_t>& bytes) {
  const uint64_t n = bytes.size();
  put(out, &kind, 1);
  put(out, &block, 4);
  put(out, &n, 8);
  put(out, bytes.data(), bytes.size());
}

// Reads what put() wrote; a short or inconsistent buffer is an error.
struct Unpack {
  const std::vector<char>& in;
  size_t at = 0;
  const char* what;
  void get(void* p, size_t n) {
    if (n > in.size() - at) throw awc::Error(std::string(what) + " ends early (" + std::to_string(in.size()) + " bytes)");
    std::memcpy(p, in.data() + at, n);
    at += n;
  }
  std::vector<uint8_t> bytes() {
    uint64_t n = 0;
    get(&n, 8);
    if (n > in.size() - at) throw awc::Error(std::string(what) + " ends early (" + std::to_string(in.size()) + " bytes)");
    std::vector<uint8_t> out(in.begin() + long(at), in.begin() + long(at + n));
    at += size_t(n);
    return out;
  }
  bool done() const { return at == in.size(); }
};

std::vector<uint8_t> readFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw awc::Error(path + ": cannot read a finished block stream (" + std::strerror(errno) + ")");
  std::vector<uint8_t> out((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) throw awc::Error(path + ": cannot read a finished block stream");
  return out;
}

void writeFile(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  f.close();
  if (!f) throw awc::Error(path + ": cannot write a block stream received from another rank (" + std::strerror(errno) + ")");
}

} // namespace

int firstBlockOfRank(int rank, int blocks, int ranks) { return int(int64_t(blocks) * rank / ranks); }

BlocksOnRanks::BlocksOnRanks(const std::string& path, const double* firstFrame, int64_t numPoints,
                             const awc::PolygonCells& cells, const awc::EncoderOptions& options,
                             const std::vector<awc::FieldInfo>& fields, int blocks, int ranks)
    : File(path, firstFrame, numPoints, cells, options, fields, blocks), Ranks(ranks), Queued(size_t(ranks)) {}

void BlocksOnRanks::AddFrame(double time, const double* positions, const std::vector<awc::DataArray>& arrays) {
  this->File.addFrame(time, positions, arrays);
  const int K = this->File.numBlocks();
  for (int r = 0; r < this->Ranks; ++r) {
    for (int b = firstBlockOfRank(r, K, this->Ranks); b < firstBlockOfRank(r + 1, K, this->Ranks); ++b) {
      if (!this->Opened) {
        putEntry(this->Queued[size_t(r)], Opening, uint32_t(b), this->File.openingMessage(b));
      }
      putEntry(this->Queued[size_t(r)], Frame, uint32_t(b), this->File.frameMessage(b, time, positions, arrays));
    }
  }
  this->Opened = true;
}

std::vector<char> BlocksOnRanks::TakeBundle(int rank) {
  std::vector<char> out;
  out.swap(this->Queued.at(size_t(rank)));
  return out;
}

const awc::EncoderStats& BlocksOnRanks::Finish(const std::vector<std::vector<char>>& results) {
  const int K = this->File.numBlocks();
  std::vector<std::vector<uint8_t>> figures(static_cast<size_t>(K));
  for (size_t r = 0; r < results.size(); ++r) {
    const std::string what = "the blocks' result of MPI rank " + std::to_string(r);
    Unpack in{results[r], 0, what.c_str()};
    while (!in.done()) {
      uint32_t block = 0;
      uint8_t withStream = 0;
      in.get(&block, 4);
      in.get(&withStream, 1);
      if (block >= uint32_t(K) || !figures[block].empty()) {
        throw awc::Error(what + ": block " + std::to_string(block) + " is not one of the " + std::to_string(K) +
                         " blocks, or came twice");
      }
      figures[block] = in.bytes();
      if (withStream) {
        writeFile(this->File.streamPath(int(block)), in.bytes());
        ++this->Received;
      }
    }
  }
  for (int b = 0; b < K; ++b) {
    if (figures[size_t(b)].empty()) throw awc::Error("spatial block " + std::to_string(b) + ": no rank finished it");
  }
  return this->File.finish(figures);
}

RankBlocks::~RankBlocks() {
  this->Streams.clear();  // an unfinished stream encoder removes its own file
  for (const std::string& p : this->Finished) std::remove(p.c_str());
}

void RankBlocks::Take(const std::vector<char>& bundle) {
  Unpack in{bundle, 0, "a bundle of block messages"};
  while (!in.done()) {
    uint8_t kind = 0;
    uint32_t block = 0;
    in.get(&kind, 1);
    in.get(&block, 4);
    const std::vector<uint8_t> message = in.bytes();
    if (kind == Opening) {
      try {
        this->Streams.emplace_back(
          new awc::BlockStreamEncoder(awc::blockStreamPath(this->Target, int(block)), message));
      } catch (const std::exception& e) {
        throw awc::Error("spatial block " + std::to_string(block) + ": " + e.what());
      }
      continue;
    }
    awc::BlockStreamEncoder* stream = nullptr;
    for (const auto& s : this->Streams) {
      if (s->block() == int(block)) stream = s.get();
    }
    if (kind != Frame || !stream) {
      throw awc::Error("a bundle of block messages: an entry of kind " + std::to_string(kind) + " for block " +
                       std::to_string(block) + ", which this rank does not encode");
    }
    try {
      stream->addFrame(message);
    } catch (const std::exception& e) {
      throw awc::Error("spatial block " + std::to_string(block) + ": " + e.what());
    }
  }
}

std::vector<char> RankBlocks::Finish(bool withStreams) {
  std::vector<char> out;
  for (const auto& s : this->Streams) {
    const uint32_t block = uint32_t(s->block());
    const uint8_t flag = withStreams ? 1 : 0;
    const std::vector<uint8_t> figures = s->finish();
    const std::string path = awc::blockStreamPath(this->Target, int(block));
    this->Finished.push_back(path);
    put(out, &block, 4);
    put(out, &flag, 1);
    const uint64_t n = figures.size();
    put(out, &n, 8);
    put(out, figures.data(), figures.size());
    if (withStreams) {
      const std::vector<uint8_t> stream = readFile(path);
      const uint64_t m = stream.size();
      put(out, &m, 8);
      put(out, stream.data(), stream.size());
      std::remove(path.c_str());
    }
  }
  this->Streams.clear();
  return out;
}

} // namespace awc_vtk
