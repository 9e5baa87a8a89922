// The only translation unit that includes PCL (its io headers cost seconds to compile).

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

#include "dataset/model_files.h"
#include "dataset/organized_scan.h"
#include "dataset/point_normals.h"
#include "dataset/text_scan.h"
#include "util/error.h"
#include "util/files.h"

namespace evalrun {
namespace {

constexpr int kNormalNeighbours = 16;
// Splats of 0.75 x the 4th-neighbour spacing overlap on a regular grid (0.71 would just touch).
constexpr double kSplatPerSpacing = 0.75;

const pcl::PCLPointField* FindField(const pcl::PCLPointCloud2& cloud, const char* name) {
  for (const auto& f : cloud.fields)
    if (f.name == name) return &f;
  return nullptr;
}

double ReadReal(const uint8_t* point, const pcl::PCLPointField& field) {
  const uint8_t* at = point + field.offset;
  switch (field.datatype) {
    case pcl::PCLPointField::FLOAT32: {
      float v;
      std::memcpy(&v, at, sizeof(v));
      return v;
    }
    case pcl::PCLPointField::FLOAT64: {
      double v;
      std::memcpy(&v, at, sizeof(v));
      return v;
    }
    default:
      return std::nan("");  // rejected before reading
  }
}

// A coordinate as a float: NaN (no measurement) when it is not finite or beyond a float's range
// (a float64 field of 1e300: casting it would be undefined, and inf would poison every bound).
float ToFloat(double v) {
  return std::abs(v) <= std::numeric_limits<float>::max() ? static_cast<float>(v) : std::nanf("");
}

bool IsReal(const pcl::PCLPointField* field) {
  return field->datatype == pcl::PCLPointField::FLOAT32 ||
         field->datatype == pcl::PCLPointField::FLOAT64;
}

// PCL 1.13 does not stop reading the header at DATA: it goes on while the lines after it are
// empty, comments or begin with a header key (matched by prefix), so data that begins like
// "COLUMNS ..." or "SIZE ..." is parsed as header lines and its arrays are read past their end
// (a crash). Such a body is refused.
void CheckBodyIsNotHeader(const std::string& path, const std::string& bytes, size_t body) {
  static constexpr std::string_view kPclKeys[] = {"VERSION",   "FIELDS", "COLUMNS", "SIZE",
                                                  "TYPE",      "COUNT",  "WIDTH",   "HEIGHT",
                                                  "VIEWPOINT", "POINTS", "DATA"};
  for (size_t at = body; at < bytes.size();) {
    size_t end = bytes.find('\n', at);
    if (end == std::string::npos) end = bytes.size();
    std::string_view line(bytes.data() + at, end - at);
    at = end + 1;
    if (line.empty()) continue;  // PCL skips these before trimming
    const size_t first = line.find_first_not_of(" \t\r\v\f");
    if (first == std::string_view::npos) return;  // blank once trimmed: PCL stops here
    line.remove_prefix(first);
    if (line.front() == '#') continue;
    for (const std::string_view key : kPclKeys)
      if (line.substr(0, key.size()) == key)
        throw InputError(fmt::format(
            "{}: the data after the DATA line begins with '{}', which PCL would read as a header "
            "line: expected the points right after DATA",
            path, key));
    return;
  }
}

// PCL 1.13 crashes on some malformed headers (a file without FIELDS, for one), so the header
// and the data size are checked here first, the way PCL will read them.
void CheckPcdHeader(const std::string& path, const std::string& bytes) {
  const auto fail = [&](const std::string& message) { throw InputError(path + ": " + message); };
  LineScanner scanner(bytes);
  std::string_view line;
  std::vector<std::string_view> tokens;
  std::vector<std::string> fields;
  std::vector<size_t> sizes, counts;
  std::vector<char> types;
  uint64_t width = 0, height = 1, points = 0;
  bool has_points = false;
  std::string data;
  std::set<std::string> keys_seen;
  while (data.empty()) {
    if (!scanner.Next(&line)) fail("not a PCD file (no DATA line in its header)");
    SplitBlanks(line, &tokens);
    if (tokens.empty() || tokens[0].front() == '#') continue;
    // PCL matches keys by prefix ("COUNTb" is COUNT) and takes a repeated key again, reading
    // past its arrays: only the format's keys, each once, get as far as PCL.
    const std::string_view key = tokens[0] == "COLUMNS" ? "FIELDS" : tokens[0];
    static constexpr std::string_view kKeys[] = {"VERSION", "FIELDS", "SIZE",   "TYPE",
                                                 "COUNT",   "WIDTH",  "HEIGHT", "VIEWPOINT",
                                                 "POINTS",  "DATA"};
    if (std::find(std::begin(kKeys), std::end(kKeys), key) == std::end(kKeys))
      fail(
          fmt::format("not a PCD file or a malformed header: line {}: expected a header key "
                      "(VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, VIEWPOINT, POINTS, "
                      "DATA), found '{}'",
                      scanner.line_number(), tokens[0]));
    if (!keys_seen.insert(std::string(key)).second)
      fail(fmt::format("header line {}: expected {} once, found it again", scanner.line_number(),
                       key));
    const auto numbers = [&](std::vector<size_t>* out) {
      out->clear();
      for (size_t i = 1; i < tokens.size(); ++i) {
        size_t v = 0;
        if (!ParseNumber(tokens[i], &v))
          fail(
              fmt::format("header line {}: expected numbers after {}", scanner.line_number(), key));
        out->push_back(v);
      }
    };
    const auto one_number = [&](uint64_t* out) {
      if (tokens.size() != 2 || !ParseNumber(tokens[1], out))
        fail(fmt::format("header line {}: expected one number after {}", scanner.line_number(),
                         key));
    };
    if (key == "FIELDS") {
      fields.assign(tokens.begin() + 1, tokens.end());
    } else if (key == "SIZE") {
      numbers(&sizes);
    } else if (key == "COUNT") {
      numbers(&counts);
    } else if (key == "TYPE") {
      types.clear();
      for (size_t i = 1; i < tokens.size(); ++i)
        types.push_back(tokens[i].size() == 1 ? tokens[i][0] : '?');
    } else if (key == "WIDTH") {
      one_number(&width);
    } else if (key == "HEIGHT") {
      one_number(&height);
    } else if (key == "POINTS") {
      one_number(&points);
      has_points = true;
    } else if (key == "DATA") {
      data = tokens.size() == 2 ? std::string(tokens[1]) : "?";
    }
  }
  CheckBodyIsNotHeader(path, bytes, scanner.position());
  for (const char* axis : {"x", "y", "z"})
    if (std::find(fields.begin(), fields.end(), axis) == fields.end())
      fail("expected fields x, y, z in the header, found '" +
           fmt::format("{}", fmt::join(fields, " ")) + "'");
  if (counts.empty()) counts.assign(fields.size(), 1);  // COUNT is optional
  if (sizes.size() != fields.size() || types.size() != fields.size() ||
      counts.size() != fields.size())
    fail("header SIZE, TYPE and COUNT do not match its FIELDS");
  size_t point_size = 0;
  for (size_t i = 0; i < fields.size(); ++i) {
    const bool valid_type =
        types[i] == 'F' ? (sizes[i] == 4 || sizes[i] == 8)
                        : (types[i] == 'I' || types[i] == 'U') &&
                              (sizes[i] == 1 || sizes[i] == 2 || sizes[i] == 4 || sizes[i] == 8);
    if (!valid_type || counts[i] == 0)
      fail(fmt::format("header field {} has an invalid SIZE/TYPE/COUNT", fields[i]));
    point_size += sizes[i] * counts[i];
  }
  if (!has_points) points = width * height;
  if (points == 0 || points != width * height)
    fail(fmt::format("header POINTS {} does not match WIDTH x HEIGHT ({} x {}), or is 0", points,
                     width, height));
  const size_t body = bytes.size() - std::min(bytes.size(), scanner.position());
  if (data == "binary") {
    if (body < points * point_size)
      fail(fmt::format("truncated: {} bytes of data, {} points need {}", body, points,
                       points * point_size));
  } else if (data == "binary_compressed") {
    uint32_t compressed = 0, uncompressed = 0;
    if (body >= 8) {
      std::memcpy(&compressed, bytes.data() + scanner.position(), 4);
      std::memcpy(&uncompressed, bytes.data() + scanner.position() + 4, 4);
    }
    if (body < 8 || body - 8 < compressed)
      fail(fmt::format("truncated: {} bytes of compressed data, the file holds {}", compressed,
                       body < 8 ? 0 : body - 8));
    if (uncompressed != points * point_size)
      fail(fmt::format("corrupt: {} bytes when decompressed, {} points need {}", uncompressed,
                       points, points * point_size));
  } else if (data != "ascii") {
    fail("DATA '" + data + "': expected ascii, binary or binary_compressed");
  }
}

// Reads a checked PCD file with PCL. Throws InputError naming the file.
void ReadPcdFile(const std::string& path, Hasher* content, pcl::PCLPointCloud2* cloud,
                 Eigen::Vector4f* origin) {
  const std::string bytes = ReadFile(path);  // also gives the clear "cannot open" error
  if (content != nullptr) content->Add(bytes);
  CheckPcdHeader(path, bytes);
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  int version = 0;
  int status = -1;
  try {
    pcl::PCDReader reader;
    status = reader.read(path, *cloud, *origin, orientation, version);
  } catch (const std::exception& e) {
    throw InputError(path + ": PCL cannot read this PCD file: " + e.what());
  }
  if (status < 0)
    throw InputError(path + ": PCL cannot read this PCD file (truncated or corrupt?)");
  if (cloud->data.size() < static_cast<size_t>(cloud->width) * cloud->height * cloud->point_step)
    throw InputError(path + ": truncated: fewer data bytes than its points need");
}

struct XyzRgbFields {
  const pcl::PCLPointField* x = nullptr;
  const pcl::PCLPointField* y = nullptr;
  const pcl::PCLPointField* z = nullptr;
  const pcl::PCLPointField* rgb = nullptr;  // null: no colour
};

XyzRgbFields FindXyzRgb(const std::string& path, const pcl::PCLPointCloud2& cloud) {
  XyzRgbFields f{FindField(cloud, "x"), FindField(cloud, "y"), FindField(cloud, "z"),
                 FindField(cloud, "rgb")};
  if (!f.x || !f.y || !f.z || !IsReal(f.x) || !IsReal(f.y) || !IsReal(f.z))
    throw InputError(path + ": expected float fields x, y, z");
  if (f.rgb == nullptr) f.rgb = FindField(cloud, "rgba");
  if (f.rgb != nullptr && pcl::getFieldSize(f.rgb->datatype) != 4)
    throw InputError(path + ": expected a 4-byte packed rgb/rgba field");
  return f;
}

Rgb8 ReadPackedRgb(const uint8_t* point, const pcl::PCLPointField& field) {
  uint32_t packed;  // 0xAARRGGBB, as PCL packs it
  std::memcpy(&packed, point + field.offset, sizeof(packed));
  return {static_cast<uint8_t>(packed >> 16), static_cast<uint8_t>(packed >> 8),
          static_cast<uint8_t>(packed)};
}

}  // namespace

OrganizedScan LoadOrganizedPcd(const std::string& path) {
  pcl::PCLPointCloud2 cloud;
  Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  ReadPcdFile(path, nullptr, &cloud, &origin);
  if (cloud.height <= 1)
    throw InputError(fmt::format(
        "{}: expected an organized scan (HEIGHT > 1, one point per pixel), found {} x {} points",
        path, cloud.width, cloud.height));
  const XyzRgbFields f = FindXyzRgb(path, cloud);
  OrganizedScan scan;
  scan.width = static_cast<int>(cloud.width);
  scan.height = static_cast<int>(cloud.height);
  const size_t count = static_cast<size_t>(cloud.width) * cloud.height;
  scan.xyz.resize(count);
  if (f.rgb != nullptr) scan.rgb.resize(count);
  const float nan = std::nanf("");
  for (size_t i = 0; i < count; ++i) {
    const uint8_t* point = cloud.data.data() + i * cloud.point_step;
    Eigen::Vector3f p(ToFloat(ReadReal(point, *f.x)), ToFloat(ReadReal(point, *f.y)),
                      ToFloat(ReadReal(point, *f.z)));
    if (!p.allFinite() || p.z() <= 0) p.setConstant(nan);  // no depth measured there
    scan.xyz[i] = p;
    if (f.rgb != nullptr) scan.rgb[i] = ReadPackedRgb(point, *f.rgb);
  }
  return scan;
}

Mesh LoadPcd(const std::string& path, Hasher* content) {
  pcl::PCLPointCloud2 cloud;
  Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  ReadPcdFile(path, content, &cloud, &origin);
  const XyzRgbFields fields = FindXyzRgb(path, cloud);
  const pcl::PCLPointField* x = fields.x;
  const pcl::PCLPointField* y = fields.y;
  const pcl::PCLPointField* z = fields.z;
  const pcl::PCLPointField* rgb = fields.rgb;
  const pcl::PCLPointField* normal[3] = {FindField(cloud, "normal_x"), FindField(cloud, "normal_y"),
                                         FindField(cloud, "normal_z")};
  const bool file_normals = normal[0] && normal[1] && normal[2] && IsReal(normal[0]) &&
                            IsReal(normal[1]) && IsReal(normal[2]);

  const size_t count = static_cast<size_t>(cloud.width) * cloud.height;
  Mesh mesh;
  mesh.is_point_cloud = true;
  std::vector<bool> usable_normal;
  for (size_t i = 0; i < count; ++i) {
    const uint8_t* point = cloud.data.data() + i * cloud.point_step;
    const Eigen::Vector3f p(ToFloat(ReadReal(point, *x)), ToFloat(ReadReal(point, *y)),
                            ToFloat(ReadReal(point, *z)));
    if (!p.allFinite()) continue;  // no depth measured there
    mesh.positions.push_back(p);
    if (rgb != nullptr) mesh.colors.push_back(ReadPackedRgb(point, *rgb));
    if (file_normals) {
      const Eigen::Vector3d n(ReadReal(point, *normal[0]), ReadReal(point, *normal[1]),
                              ReadReal(point, *normal[2]));
      const bool usable = n.allFinite() && n.norm() > 1e-12 && std::isfinite(n.norm());
      usable_normal.push_back(usable);
      mesh.normals.push_back(usable ? Eigen::Vector3f(n.normalized().cast<float>())
                                    : Eigen::Vector3f::UnitZ());
    }
  }
  if (mesh.positions.size() < 3)
    throw InputError(fmt::format("{}: {} points with finite coordinates, expected at least 3", path,
                                 mesh.positions.size()));

  const PointNeighbourhoodStats stats =
      AnalysePointNeighbourhoods(mesh.positions, kNormalNeighbours);
  mesh.splat_radius = static_cast<float>(kSplatPerSpacing * stats.median_spacing);
  if (!file_normals ||
      std::find(usable_normal.begin(), usable_normal.end(), false) != usable_normal.end()) {
    // A single scan faces its sensor; a merged model (sensor inside it) faces outwards.
    Eigen::AlignedBox3f bounds;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const auto& p : mesh.positions) {
      bounds.extend(p);
      centroid += p.cast<double>();
    }
    centroid /= static_cast<double>(mesh.positions.size());
    const Eigen::Vector3f sensor = origin.head<3>();
    const bool towards_sensor = !bounds.contains(sensor);
    mesh.normals.resize(mesh.positions.size());
    usable_normal.resize(mesh.positions.size(), false);
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
      if (usable_normal[i]) continue;
      Eigen::Vector3f n = stats.normals[i];
      const Eigen::Vector3f outward =
          towards_sensor ? Eigen::Vector3f(sensor - mesh.positions[i])
                         : Eigen::Vector3f(mesh.positions[i] - centroid.cast<float>());
      if (n.dot(outward) < 0) n = -n;
      mesh.normals[i] = n;
    }
  }
  return mesh;
}

}  // namespace evalrun
