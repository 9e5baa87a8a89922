#include "match/database.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "util/error.h"

namespace evalrun {
namespace {

using std::string_literals::operator""s;

Database RandomDatabase(size_t dimension, size_t entries, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uniform(0, 1);
  Database database(dimension);
  for (size_t i = 0; i < entries; ++i) {
    std::vector<float> histogram(dimension);
    for (float& value : histogram) value = uniform(rng);
    database.Add(histogram, EntryLabel{static_cast<int32_t>(i % 3), static_cast<int32_t>(i),
                                       static_cast<int32_t>(i % 2)});
  }
  return database;
}

// The InputError message of loading `bytes` ("" if it loads).
std::string LoadError(const std::string& bytes) {
  try {
    Database::Deserialize(bytes, "cache/db.bin");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(DatabaseTest, RowsArePaddedAndAligned) {
  Database database(3);
  database.Add(std::vector<float>{1, 2, 3}, EntryLabel{4, 7, 0});
  database.AddSignature({{4, 5, 6}, {7, 8, 9}}, 2, 8);
  EXPECT_EQ(database.size(), 3u);
  EXPECT_EQ(database.stride(), 16u);
  EXPECT_EQ(database.object_count(), 5);
  for (size_t i = 0; i < database.size(); ++i) {
    EXPECT_EQ(reinterpret_cast<uintptr_t>(database.row(i)) % 64, 0u);
    for (size_t j = 3; j < 16; ++j) EXPECT_EQ(database.row(i)[j], 0.0f);
  }
  EXPECT_EQ(database.row(2)[1], 8.0f);
  EXPECT_EQ(database.label(2), (EntryLabel{2, 8, 1}));
  EXPECT_EQ(database.histogram(1).size, 3u);
}

TEST(DatabaseTest, BadHistogramsAreBugs) {
  Database database(3);
  EXPECT_THROW(database.Add(std::vector<float>{1, 2}, EntryLabel{}), std::logic_error);
  EXPECT_THROW(database.Add(std::vector<float>{1, NAN, 3}, EntryLabel{}), std::logic_error);
  EXPECT_THROW(database.Add(std::vector<float>{1, 2, 3}, EntryLabel{-1, 0, 0}), std::logic_error);
  EXPECT_THROW(Database(0), std::logic_error);
}

TEST(DatabaseTest, SerialiseRoundTripIsBitExact) {
  Database database = RandomDatabase(37, 50, 1);
  // Values whose bits a text round trip or a careless copy would change.
  database.Add(std::vector<float>(37, -0.0f), EntryLabel{9, 1, 3});
  std::vector<float> awkward(37, std::numeric_limits<float>::denorm_min());
  awkward[0] = std::numeric_limits<float>::max();
  awkward[1] = 1e-38f;
  database.Add(awkward, EntryLabel{0, 2, 0});
  database.set_metadata("{\"descriptor\": \"vcsh\"}\n\0binary"s);
  const std::string bytes = database.Serialize();
  const Database loaded = Database::Deserialize(bytes, "memory");
  EXPECT_TRUE(loaded == database);
  EXPECT_EQ(loaded.metadata(), database.metadata());
  EXPECT_EQ(loaded.object_count(), database.object_count());
  for (size_t i = 0; i < database.size(); ++i)
    EXPECT_EQ(std::memcmp(loaded.row(i), database.row(i), 37 * sizeof(float)), 0);
  EXPECT_TRUE(std::signbit(loaded.row(50)[0]));
  EXPECT_EQ(loaded.Serialize(), bytes);
}

TEST(DatabaseTest, EmptyDatabaseRoundTrips) {
  const Database empty(960);
  const Database loaded = Database::Deserialize(empty.Serialize(), "memory");
  EXPECT_TRUE(loaded == empty);
  EXPECT_EQ(loaded.dimension(), 960u);
}

TEST(DatabaseTest, SaveAndLoadThroughAFile) {
  const auto folder =
      std::filesystem::temp_directory_path() / ("evalrun_match_db_" + std::to_string(::getpid()));
  const std::string path = (folder / "nested" / "train.db").string();
  const Database database = RandomDatabase(960, 20, 2);
  database.Save(path);
  EXPECT_TRUE(Database::Load(path) == database);
  // The same checks on the file path as in memory: a truncated and a corrupted file.
  const std::string bytes = database.Serialize();
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size() - 100));
  EXPECT_THROW(
      {
        try {
          Database::Load(path);
        } catch (const InputError& e) {
          EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
          throw;
        }
      },
      InputError);
  std::string corrupt = bytes;
  corrupt[bytes.size() / 2] ^= 1;
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(corrupt.data(), static_cast<std::streamsize>(corrupt.size()));
  EXPECT_THROW(Database::Load(path), InputError);
  std::filesystem::remove_all(folder);
  try {
    Database::Load(path);
    FAIL() << "loaded a missing file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
}

TEST(DatabaseTest, EveryTruncationIsAnError) {
  Database database = RandomDatabase(5, 4, 3);
  database.set_metadata("meta");
  const std::string bytes = database.Serialize();
  for (size_t size = 0; size < bytes.size(); ++size) {
    const std::string message = LoadError(bytes.substr(0, size));
    EXPECT_NE(message, "") << "loaded " << size << " of " << bytes.size() << " bytes";
    EXPECT_NE(message.find("cache/db.bin"), std::string::npos) << message;
  }
  EXPECT_NE(LoadError(bytes.substr(0, 10)).find("truncated"), std::string::npos);
  EXPECT_NE(LoadError(bytes.substr(0, bytes.size() - 1)).find("truncated"), std::string::npos);
  EXPECT_NE(LoadError(bytes + "x").find("after the last entry"), std::string::npos);
}

TEST(DatabaseTest, CorruptionIsAnError) {
  const std::string bytes = RandomDatabase(16, 10, 4).Serialize();
  // Any flipped bit after the header fails the checksum.
  for (size_t offset : {size_t{40}, size_t{45}, bytes.size() / 2, bytes.size() - 1}) {
    std::string corrupt = bytes;
    corrupt[offset] = static_cast<char>(corrupt[offset] ^ 0x10);
    EXPECT_NE(LoadError(corrupt).find("checksum"), std::string::npos) << offset;
  }
  std::string magic = bytes;
  magic[0] = 'X';
  EXPECT_NE(LoadError(magic).find("magic"), std::string::npos);
  std::string version = bytes;
  version[8] = 2;
  EXPECT_NE(LoadError(version).find("version 2"), std::string::npos);
  // A header promising far more entries than the file holds (no overflow, no huge allocation).
  std::string huge = bytes;
  const uint64_t count = std::numeric_limits<uint64_t>::max() / 3;
  std::memcpy(huge.data() + 16, &count, sizeof(count));
  EXPECT_NE(LoadError(huge).find("truncated"), std::string::npos);
  std::string huge_metadata = bytes;
  std::memcpy(huge_metadata.data() + 24, &count, sizeof(count));
  EXPECT_NE(LoadError(huge_metadata).find("truncated"), std::string::npos);
  std::string zero_dimension = bytes;
  std::memset(zero_dimension.data() + 12, 0, 4);
  EXPECT_NE(LoadError(zero_dimension).find("dimension 0"), std::string::npos);
  EXPECT_NE(LoadError("not a database at all, just some text").find("magic"), std::string::npos);
}

}  // namespace
}  // namespace evalrun
