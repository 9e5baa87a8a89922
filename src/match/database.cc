// Database file format, version 1 (little-endian, no padding):
//
//   offset  size  field
//        0     8  magic "EVRMATCH"
//        8     4  uint32 format version (1)
//       12     4  uint32 dimension D (>= 1)
//       16     8  uint64 entry count N
//       24     8  uint64 metadata length M
//       32     8  uint64 checksum of bytes [40, end) (Checksum below)
//       40     M  metadata
//   40 + M   12N  labels: int32 object, view, histogram per entry
//              4ND  bins: float32, row after row, D per row (no padding)
//
// The file must be exactly that long: a truncated or extended file, a wrong magic or version,
// or a checksum mismatch is an InputError, never a crash or a silently short database.

#include "match/database.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "util/error.h"
#include "util/files.h"

namespace evalrun {

namespace {

constexpr char kMagic[8] = {'E', 'V', 'R', 'M', 'A', 'T', 'C', 'H'};
constexpr uint32_t kVersion = 1;
constexpr size_t kHeaderBytes = 40;
constexpr size_t kLabelBytes = 12;

bool HostIsLittleEndian() {
  const uint32_t one = 1;
  unsigned char first;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

// 64-bit checksum of a byte stream: four interleaved multiply-xorshift lanes over 8-byte words,
// so a 237 MB database checks in ~15 ms (util's byte-serial FNV-1a: ~300 ms). Not
// cryptographic: it catches truncation, bit rot and partial writes. Fed in pieces (a file is
// read row by row), it gives the value of the whole stream.
class Checksum {
 public:
  void Update(const char* data, size_t size) {
    if (size == 0) return;
    total_ += size;
    if (carried_ > 0) {
      const size_t take = std::min(size, sizeof(carry_) - carried_);
      std::memcpy(carry_ + carried_, data, take);
      carried_ += take;
      data += take;
      size -= take;
      if (carried_ < sizeof(carry_)) return;
      Mix(carry_);
      carried_ = 0;
    }
    for (; size >= sizeof(carry_); data += sizeof(carry_), size -= sizeof(carry_)) Mix(data);
    std::memcpy(carry_, data, size);
    carried_ = size;
  }

  uint64_t Digest() const {
    uint64_t hash = total_;
    for (size_t i = 0; i < carried_; ++i)
      hash = (hash ^ static_cast<unsigned char>(carry_[i])) * kMultiplier;
    for (uint64_t lane : lanes_) {
      hash = (hash ^ lane) * kMultiplier;
      hash ^= hash >> 31;
    }
    return hash;
  }

 private:
  static constexpr uint64_t kMultiplier = 0x9e3779b97f4a7c15ULL;

  void Mix(const char* group) {
    for (int lane = 0; lane < 4; ++lane) {
      uint64_t word;
      std::memcpy(&word, group + 8 * lane, 8);
      lanes_[lane] = (lanes_[lane] ^ word) * kMultiplier;
      lanes_[lane] ^= lanes_[lane] >> 29;
    }
  }

  uint64_t lanes_[4] = {0x243f6a8885a308d3ULL, 0x13198a2e03707344ULL, 0xa4093822299f31d0ULL,
                        0x082efa98ec4e6c89ULL};
  char carry_[32];
  size_t carried_ = 0;
  uint64_t total_ = 0;
};

[[noreturn]] void Fail(const std::string& source, const std::string& message) {
  throw InputError(source + ": not a usable match database: " + message);
}

template <typename T>
void Put(std::string* out, size_t* offset, const T& value) {
  std::memcpy(out->data() + *offset, &value, sizeof(T));
  *offset += sizeof(T);
}

template <typename T>
T Get(const char* bytes, size_t offset) {
  T value;
  std::memcpy(&value, bytes + offset, sizeof(T));
  return value;
}

// Bytes in memory.
class MemoryReader : public histogram_internal::ByteReader {
 public:
  explicit MemoryReader(std::string_view bytes) : bytes_(bytes) {}
  void Read(void* out, size_t size) override {
    if (size == 0) return;
    std::memcpy(out, bytes_.data() + offset_, size);
    offset_ += size;
  }

 private:
  std::string_view bytes_;
  size_t offset_ = 0;
};

// A file, read piece by piece straight into the database (no 237 MB staging copy).
class FileReader : public histogram_internal::ByteReader {
 public:
  FileReader(std::ifstream& in, const std::string& path) : in_(in), path_(path) {}
  void Read(void* out, size_t size) override {
    in_.read(static_cast<char*>(out), static_cast<std::streamsize>(size));
    if (!in_) Fail(path_, "read error");
  }

 private:
  std::ifstream& in_;
  const std::string& path_;
};

}  // namespace

Database::Database(size_t dimension) : dimension_(dimension), stride_((dimension + 15) / 16 * 16) {
  EVALRUN_CHECK(dimension >= 1 && dimension <= std::numeric_limits<uint32_t>::max(),
                "database dimension " + std::to_string(dimension));
}

void Database::Reserve(size_t entries) {
  values_.reserve(entries * stride_);
  labels_.reserve(entries);
}

void Database::Add(Bins histogram, const EntryLabel& label) {
  EVALRUN_CHECK(histogram.size == dimension_, "a histogram of " + std::to_string(histogram.size) +
                                                  " bins for a database of " +
                                                  std::to_string(dimension_));
  EVALRUN_CHECK(label.object >= 0 && label.view >= 0 && label.histogram >= 0,
                "negative id in an entry label");
  for (size_t i = 0; i < histogram.size; ++i)
    EVALRUN_CHECK(std::isfinite(histogram.data[i]), "non-finite bin " + std::to_string(i));
  values_.insert(values_.end(), histogram.data, histogram.data + histogram.size);
  values_.resize(values_.size() + (stride_ - dimension_), 0.0f);
  labels_.push_back(label);
  if (label.object >= object_count_) object_count_ = label.object + 1;
}

void Database::AddSignature(const std::vector<std::vector<float>>& histograms, int32_t object,
                            int32_t view) {
  for (size_t i = 0; i < histograms.size(); ++i)
    Add(histograms[i], EntryLabel{object, view, static_cast<int32_t>(i)});
}

bool Database::operator==(const Database& other) const {
  if (dimension_ != other.dimension_ || labels_.size() != other.labels_.size() ||
      metadata_ != other.metadata_)
    return false;
  for (size_t i = 0; i < labels_.size(); ++i)
    if (!(labels_[i] == other.labels_[i])) return false;
  // Padding is always zero, so whole rows compare.
  return values_.empty() ||
         std::memcmp(values_.data(), other.values_.data(), values_.size() * sizeof(float)) == 0;
}

std::string Database::Serialize() const {
  EVALRUN_CHECK(HostIsLittleEndian(), "the database format is little-endian");
  const size_t count = size();
  const size_t body = metadata_.size() + count * (kLabelBytes + dimension_ * sizeof(float));
  std::string out(kHeaderBytes + body, '\0');
  size_t offset = kHeaderBytes;
  std::memcpy(out.data() + offset, metadata_.data(), metadata_.size());
  offset += metadata_.size();
  for (const EntryLabel& label : labels_) {
    Put(&out, &offset, label.object);
    Put(&out, &offset, label.view);
    Put(&out, &offset, label.histogram);
  }
  for (size_t i = 0; i < count; ++i) {
    std::memcpy(out.data() + offset, row(i), dimension_ * sizeof(float));
    offset += dimension_ * sizeof(float);
  }
  Checksum checksum;
  checksum.Update(out.data() + kHeaderBytes, body);
  offset = 0;
  std::memcpy(out.data(), kMagic, sizeof(kMagic));
  offset += sizeof(kMagic);
  Put(&out, &offset, kVersion);
  Put(&out, &offset, static_cast<uint32_t>(dimension_));
  Put(&out, &offset, static_cast<uint64_t>(count));
  Put(&out, &offset, static_cast<uint64_t>(metadata_.size()));
  Put(&out, &offset, checksum.Digest());
  return out;
}

Database Database::ReadFrom(histogram_internal::ByteReader& reader, uint64_t size,
                            const std::string& source) {
  EVALRUN_CHECK(HostIsLittleEndian(), "the database format is little-endian");
  char header[kHeaderBytes];
  reader.Read(header, std::min<uint64_t>(size, kHeaderBytes));
  if (std::memcmp(header, kMagic, std::min<uint64_t>(size, sizeof(kMagic))) != 0)
    Fail(source, "wrong magic (expected \"EVRMATCH\")");
  if (size < kHeaderBytes) Fail(source, "truncated header (" + std::to_string(size) + " bytes)");
  const auto version = Get<uint32_t>(header, 8);
  const auto dimension = Get<uint32_t>(header, 12);
  const auto count = Get<uint64_t>(header, 16);
  const auto metadata_size = Get<uint64_t>(header, 24);
  const auto checksum = Get<uint64_t>(header, 32);
  if (version != kVersion)
    Fail(source,
         "format version " + std::to_string(version) + ", expected " + std::to_string(kVersion));
  if (dimension == 0) Fail(source, "dimension 0");
  // Sizes are checked by division, before anything is allocated, so that a corrupt header can
  // neither overflow them nor ask for terabytes.
  const uint64_t available = size - kHeaderBytes;
  const uint64_t entry_bytes = kLabelBytes + uint64_t{dimension} * sizeof(float);
  if (metadata_size > available || count > (available - metadata_size) / entry_bytes)
    Fail(source, "truncated: the header promises " + std::to_string(count) + " entries of " +
                     std::to_string(dimension) + " bins, the file has " + std::to_string(size) +
                     " bytes");
  const uint64_t expected = kHeaderBytes + metadata_size + count * entry_bytes;
  if (size != expected)
    Fail(source, std::to_string(size - expected) + " bytes after the last entry");

  Checksum actual;
  Database database(dimension);
  database.metadata_.resize(metadata_size);
  reader.Read(database.metadata_.data(), metadata_size);
  actual.Update(database.metadata_.data(), metadata_size);
  std::vector<char> labels(count * kLabelBytes);
  reader.Read(labels.data(), labels.size());
  actual.Update(labels.data(), labels.size());
  database.labels_.resize(count);
  for (uint64_t i = 0; i < count; ++i) {
    EntryLabel& label = database.labels_[i];
    label.object = Get<int32_t>(labels.data(), i * kLabelBytes);
    label.view = Get<int32_t>(labels.data(), i * kLabelBytes + 4);
    label.histogram = Get<int32_t>(labels.data(), i * kLabelBytes + 8);
  }
  // Straight into the padded rows (the padding stays zero).
  database.values_.resize(count * database.stride_, 0.0f);
  for (uint64_t i = 0; i < count; ++i) {
    float* row = database.values_.data() + i * database.stride_;
    reader.Read(row, dimension * sizeof(float));
    actual.Update(reinterpret_cast<const char*>(row), dimension * sizeof(float));
  }
  // Content checks after the checksum, so that a corrupt file is reported as corrupt.
  if (actual.Digest() != checksum) Fail(source, "checksum mismatch (corrupt file)");
  for (const EntryLabel& label : database.labels_) {
    if (label.object < 0 || label.view < 0 || label.histogram < 0)
      Fail(source, "negative label id");
    database.object_count_ = std::max(database.object_count_, label.object + 1);
  }
  for (uint64_t i = 0; i < count; ++i)
    for (size_t j = 0; j < dimension; ++j)
      if (!std::isfinite(database.row(i)[j]))
        Fail(source, "non-finite bin in entry " + std::to_string(i));
  return database;
}

Database Database::Deserialize(std::string_view bytes, const std::string& source) {
  MemoryReader reader(bytes);
  return ReadFrom(reader, bytes.size(), source);
}

void Database::Save(const std::string& path) const { WriteFileAtomic(path, Serialize()); }

Database Database::Load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file: " + std::strerror(errno));
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size < 0 || !in) throw InputError(path + ": cannot read file size");
  FileReader reader(in, path);
  return ReadFrom(reader, static_cast<uint64_t>(size), path);
}

}  // namespace evalrun
