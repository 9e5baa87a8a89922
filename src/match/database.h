#pragma once

// The training database a matcher searches: N histograms of D bins, each labelled with the
// object, the training view and the histogram's index within that view's signature (OUR-CVFH
// gives several per view). Stored contiguously, one row per entry, each row zero-padded to a
// multiple of 16 floats and 64-byte aligned so the search loops read whole cache lines.
//
// A database is a value: built once, then only read (concurrent readers are safe). It
// serialises to a binary file for the training cache (format in database.cc).

#include <cstddef>
#include <cstdint>
#include <new>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "histogram/distance.h"

namespace evalrun {

// Where an entry came from; ids are the runner's (indices into its object and view lists).
struct EntryLabel {
  int32_t object = 0;
  int32_t view = 0;
  int32_t histogram = 0;  // index within the view's signature

  bool operator==(const EntryLabel& other) const {
    return object == other.object && view == other.view && histogram == other.histogram;
  }
};

namespace histogram_internal {

// std::allocator with 64-byte alignment (cache lines; AVX-512 loads).
template <typename T>
struct CacheAlignedAllocator {
  using value_type = T;
  static constexpr std::align_val_t kAlignment{64};
  CacheAlignedAllocator() = default;
  template <typename U>
  CacheAlignedAllocator(const CacheAlignedAllocator<U>&) {}  // NOLINT: allocator rebinding
  T* allocate(size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), kAlignment)); }
  void deallocate(T* p, size_t) { ::operator delete(p, kAlignment); }
  template <typename U>
  bool operator==(const CacheAlignedAllocator<U>&) const {
    return true;
  }
  template <typename U>
  bool operator!=(const CacheAlignedAllocator<U>&) const {
    return false;
  }
};

template <typename T>
using AlignedVector = std::vector<T, CacheAlignedAllocator<T>>;

// Where a serialised database comes from (memory or a file; database.cc).
class ByteReader {
 public:
  virtual ~ByteReader() = default;
  virtual void Read(void* out, size_t size) = 0;
};

}  // namespace histogram_internal

class Database {
 public:
  // `dimension` bins per histogram, >= 1.
  explicit Database(size_t dimension);

  size_t dimension() const { return dimension_; }
  // Floats per stored row: dimension() rounded up to a multiple of 16.
  size_t stride() const { return stride_; }
  size_t size() const { return labels_.size(); }
  bool empty() const { return labels_.empty(); }
  // One more than the largest object id (0 when empty).
  int32_t object_count() const { return object_count_; }

  void Reserve(size_t entries);
  // Appends one histogram. Its size must be dimension(), its bins finite and the label's ids
  // >= 0; anything else is a caller's bug (std::logic_error).
  void Add(Bins histogram, const EntryLabel& label);
  // Appends every histogram of one view's signature, labelled histogram 0, 1, ...
  void AddSignature(const std::vector<std::vector<float>>& histograms, int32_t object,
                    int32_t view);

  Bins histogram(size_t entry) const { return Bins(row(entry), dimension_); }
  // stride() floats: the histogram, then zeros.
  const float* row(size_t entry) const { return values_.data() + entry * stride_; }
  const EntryLabel& label(size_t entry) const { return labels_[entry]; }

  // Free text stored with the database (e.g. what produced it, for the training cache).
  const std::string& metadata() const { return metadata_; }
  void set_metadata(std::string metadata) { metadata_ = std::move(metadata); }

  // Same dimension, labels, metadata and bit-identical bins.
  bool operator==(const Database& other) const;

  // The binary file format (see database.cc); Deserialize throws InputError naming `source`
  // when the bytes are not a complete, intact database file.
  std::string Serialize() const;
  static Database Deserialize(std::string_view bytes, const std::string& source);

  // Save writes atomically (temporary file + rename); Load reads the file straight into the
  // rows and throws InputError naming the file when it cannot be read or is truncated,
  // corrupt or of another format version.
  void Save(const std::string& path) const;
  static Database Load(const std::string& path);

 private:
  // Reads the `size`-byte file format from `reader`.
  static Database ReadFrom(histogram_internal::ByteReader& reader, uint64_t size,
                           const std::string& source);

  size_t dimension_;
  size_t stride_;
  int32_t object_count_ = 0;
  histogram_internal::AlignedVector<float> values_;
  std::vector<EntryLabel> labels_;
  std::string metadata_;
};

}  // namespace evalrun
