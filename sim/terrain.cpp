#include "sim/terrain.hpp"

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>
#include <stdexcept>
#include <type_traits>

#include <tbb/parallel_invoke.h>

#include "core/base/math.hpp"
#include "io/exr_check.hpp"
#include "io/media.hpp"
#include "io/png_check.hpp"
#include "sim/fbm.hpp"
#include "sim/path_layout.hpp"
#include "sim/random_streams.hpp"
#include "sim/surface_models.hpp"

namespace roughscan::sim {

namespace {

using core::SurfaceClass;

// Persistent bytes per heightfield cell: height 4, class 1, albedo 3, the ray caster's
// block bounds (under 0.1), one simulator's sun-visibility cache 1. Transient at
// generation: DFT buffers (real 4 + complex 8), class index and mask (1 + 1), texture and
// one class field with its cropped copy (4 + 4 + 4); the texture and the largest class's
// ground are synthesised at once, but their buffers are returned to the system as soon as
// each is done. The sum is kept at 28 + 30 (it was sized for an Embree grid of the ground):
// the measured peak of the 2 m x 4 m grass terrain, 0.35 GB (0.39 GB when the syntheses ran
// one after the other, on malloc's heap), is 44 bytes per cell, its blades included.
constexpr double kBytesPerCell = 28.0;
constexpr double kTransientBytesPerCell = 30.0;

// An empty `v` with room for n elements, its storage asked for on transparent huge pages
// before it is first touched (madvise on the 2 MiB-aligned part; the kernel may refuse):
// the arrays of a 2 M-cell terrain are otherwise thousands of 4 KiB page faults, made one
// after the other before the syntheses start, or when a sweep's run reads the terrain
// cache (sim/fbm.cpp's fields are on huge pages for the same reason).
template <class T>
void ReserveOnHugePages(std::vector<T>& v, std::size_t n) {
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  std::vector<T>().swap(v);
  v.reserve(n);
  const auto begin = reinterpret_cast<std::uintptr_t>(v.data());
  const std::uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t last = (begin + n * sizeof(T)) & ~(kHuge - 1);
  if (last > first) madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
}

// `v` = n copies of `value`, on huge pages (ReserveOnHugePages).
template <class T>
void AssignOnHugePages(std::vector<T>& v, std::size_t n, const T& value) {
  ReserveOnHugePages(v, n);
  v.assign(n, value);
}

std::string Gigabytes(double bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f GB", bytes / 1e9);
  return buf;
}

int CellsAlong(double size_m, double resolution_m) {
  return static_cast<int>(std::floor(size_m / resolution_m + 1e-9)) + 1;
}

bool InRegion(const RegionConfig& r, double x, double y) {
  switch (r.type) {
    case RegionShape::kStrip:
      return x >= r.x_from_m && x < r.x_to_m;
    case RegionShape::kPath: {
      // A random centre line is drawn once by the scenario loader (sim/path_layout.hpp).
      if (r.centre_line == PathCentreLine::kRandom) {
        if (!r.layout)
          throw std::logic_error("terrain: a random path's layout was not drawn (DrawPathLayout)");
        return r.layout->Contains(x, y);
      }
      const double centre = r.amplitude_m * std::sin(2 * core::kPi * x / r.wavelength_m);
      return std::abs(y - centre) < 0.5 * r.width_m;
    }
    case RegionShape::kPatch: {
      const double dx = x - r.center_m[0], dy = y - r.center_m[1];
      return dx * dx + dy * dy < r.radius_m * r.radius_m;
    }
  }
  throw std::invalid_argument("terrain region type outside its table");
}

// Single-channel heightmap through OpenImageIO, in stored units (integers as stored,
// floats as they are), sampled bilinearly onto the terrain grid, times height_scale.
// Heights are kept as given (pixel (0, 0) at world x = 0, y = -size_y/2).
void LoadHeightmap(const TerrainConfig& config, Terrain& t) {
  const std::string& file = config.base.file;
  // A PNG is first decoded silently (io/png_check.hpp): through OpenImageIO alone a
  // corrupt one makes libpng print a line of its own before the refusal.
  if (const std::string error = io::PngDecodeError(file); !error.empty())
    throw core::ConfigError("terrain.base.file",
                            file + ": cannot read heightmap pixels (" + error + ")");
  // An OpenEXR header is walked first (io/exr_check.hpp): OpenEXR allocates whatever size
  // a corrupt attribute claims.
  if (const std::string error = io::ExrHeaderError(file); !error.empty())
    throw core::ConfigError("terrain.base.file",
                            file + ": cannot read heightmap (" + error + ")");
  std::string open_error;
  auto in = io::media().OpenImage(file, open_error);
  // Bad files are bad input (core::ConfigError naming the key: exit 2, not a crash).
  if (!in)
    throw core::ConfigError("terrain.base.file",
                            file + ": cannot read heightmap (" + open_error + ")");
  const struct { int width, height; } spec{in->width(), in->height()};
  if (spec.width < 2 || spec.height < 2)
    throw core::ConfigError("terrain.base.file",
                            file + ": heightmap must be at least 2 x 2 pixels");
  // A corrupt header may claim any size: refuse before allocating the pixels.
  const double pixel_bytes = 4.0 * spec.width * spec.height;
  if (pixel_bytes > config.max_memory_gb * 1e9)
    throw core::ConfigError("terrain.base.file",
                            file + ": heightmap of " + std::to_string(spec.width) + " x " +
                                std::to_string(spec.height) + " px needs more than " +
                                "terrain.max_memory_gb");
  std::vector<float> px(static_cast<std::size_t>(spec.width) * spec.height);
  // A truncated file may read "successfully" with the missing part left blank while the
  // reader records an error: both are refused.
  if (!in->ReadFloat(1, px.data()))
    throw core::ConfigError("terrain.base.file",
                            file + ": cannot read heightmap pixels (" + in->error() + ")");
  // OpenImageIO maps integer formats to [0, 1]; undo that so height_scale is per stored unit.
  double unit = 1.0;
  if (in->stored() == io::PixelType::kUint8) unit = 255.0;
  if (in->stored() == io::PixelType::kUint16) unit = 65535.0;
  if (in->stored() == io::PixelType::kUint32) unit = 4294967295.0;
  Heightfield& h = t.height;
  for (int j = 0; j < h.ny; ++j) {
    const double v = std::clamp((h.y_m(j) - h.y0_m) / config.base.cell_m, 0.0, spec.height - 1.0);
    const int v0 = std::min(static_cast<int>(v), spec.height - 2);
    const double fv = v - v0;
    for (int i = 0; i < h.nx; ++i) {
      const double u = std::clamp(h.x_m(i) / config.base.cell_m, 0.0, spec.width - 1.0);
      const int u0 = std::min(static_cast<int>(u), spec.width - 2);
      const double fu = u - u0;
      const auto at = [&](int uu, int vv) {
        return px[static_cast<std::size_t>(vv) * spec.width + uu];
      };
      const double z = (1 - fv) * ((1 - fu) * at(u0, v0) + fu * at(u0 + 1, v0)) +
                       fv * ((1 - fu) * at(u0, v0 + 1) + fu * at(u0 + 1, v0 + 1));
      if (!std::isfinite(z))
        throw core::ConfigError("terrain.base.file",
                                file + ": heightmap has a non-finite value near pixel (" +
                                    std::to_string(u0) + ", " + std::to_string(v0) + ")");
      h.z[h.Index(i, j)] = static_cast<float>(z * unit * config.base.height_scale);
    }
  }
}

}  // namespace

double Heightfield::Sample(double x, double y) const {
  const double u = std::clamp(x / cell_m, 0.0, nx - 1.0);
  const double v = std::clamp((y - y0_m) / cell_m, 0.0, ny - 1.0);
  const int i = std::min(static_cast<int>(u), nx - 2), j = std::min(static_cast<int>(v), ny - 2);
  const double fu = u - i, fv = v - j;
  return (1 - fv) * ((1 - fu) * z[Index(i, j)] + fu * z[Index(i + 1, j)]) +
         fv * ((1 - fu) * z[Index(i, j + 1)] + fu * z[Index(i + 1, j + 1)]);
}

SurfaceClass SurfaceOfType(TerrainSurface type) {
  // The class entries come first, in core::kMeasurableClasses order (sim/config.hpp).
  const auto i = static_cast<std::size_t>(type);
  return i < core::kMeasurableClasses.size() ? core::kMeasurableClasses[i] : SurfaceClass::kUnknown;
}

SurfaceClass LayoutClassAt(const TerrainConfig& config, double x, double y) {
  SurfaceClass c = SurfaceOfType(config.base.type);
  for (const RegionConfig& r : config.regions)
    if (InRegion(r, x, y)) c = SurfaceOfType(r.surface);
  return c;
}

std::size_t EstimateTerrainBytes(const TerrainConfig& config) {
  const double nx = CellsAlong(config.size_m[0], config.resolution_m);
  const double ny = CellsAlong(config.size_m[1], config.resolution_m);
  const double cells = nx * ny;
  // Element classes count as if they covered the whole terrain (an upper bound).
  std::set<SurfaceClass> classes{SurfaceOfType(config.base.type)};
  for (const RegionConfig& r : config.regions) classes.insert(SurfaceOfType(r.surface));
  // Tiled terrains hold a few element tiles plus explicit elements on the tiles that
  // straddle a region boundary (taken as a tenth of the area).
  const double area = config.size_m[0] * config.size_m[1];
  const bool tiled = area > config.tile_elements_above_m2;
  const double explicit_area = tiled ? 0.1 * area + 4 * 0.25 * 0.25 : area;
  double element_bytes = 0.0;
  for (SurfaceClass c : classes) {
    const SurfaceModel& m = ModelOf(c);
    element_bytes += m.elements_per_m2 * m.bytes_per_element * explicit_area;
  }
  return static_cast<std::size_t>(cells * (kBytesPerCell + kTransientBytesPerCell) + element_bytes);
}

Terrain GenerateTerrain(const TerrainConfig& config, std::uint64_t seed) {
  // Refuse up front what cannot fit, before allocating anything.
  const double need = static_cast<double>(EstimateTerrainBytes(config));
  const double limit = config.max_memory_gb * 1e9;
  const double physical = static_cast<double>(sysconf(_SC_PHYS_PAGES)) * sysconf(_SC_PAGE_SIZE);
  char what[160];
  std::snprintf(what, sizeof what, "terrain %.3g m x %.3g m at %.3g mm", config.size_m[0],
                config.size_m[1], config.resolution_m * 1e3);
  // Too large is bad input (core::ConfigError: exit 2, one line with the estimate).
  if (need > limit)
    throw core::ConfigError("terrain.resolution_m",
                            std::string(what) + " needs about " + Gigabytes(need) +
                                ", more than terrain.max_memory_gb = " + Gigabytes(limit) +
                                "; use a coarser terrain.resolution_m or a smaller terrain.size_m");
  if (physical > 0 && need > 0.8 * physical)
    throw core::ConfigError("terrain.resolution_m",
                            std::string(what) + " needs about " + Gigabytes(need) +
                                ", more than 80 % of this machine's " + Gigabytes(physical) +
                                " of memory; use a coarser terrain.resolution_m");

  Terrain t;
  Heightfield& h = t.height;
  h.cell_m = config.resolution_m;
  h.nx = CellsAlong(config.size_m[0], config.resolution_m);
  h.ny = CellsAlong(config.size_m[1], config.resolution_m);
  h.y0_m = -0.5 * (h.ny - 1) * h.cell_m;
  const std::size_t cells = static_cast<std::size_t>(h.nx) * h.ny;
  AssignOnHugePages(h.z, cells, 0.0f);
  AssignOnHugePages(t.surface, cells, SurfaceClass::kUnknown);
  AssignOnHugePages(t.albedo, 3 * cells, std::uint8_t{0});

  // Class map from the layout, then one generator per class present, on its cells.
  std::vector<std::uint8_t> class_index;
  AssignOnHugePages(class_index, cells, std::uint8_t{0});
  const SurfaceClass base_class = SurfaceOfType(config.base.type);
  std::vector<SurfaceClass> region_class;
  for (const RegionConfig& r : config.regions) region_class.push_back(SurfaceOfType(r.surface));
  for (int j = 0; j < h.ny; ++j)
    for (int i = 0; i < h.nx; ++i) {
      SurfaceClass c = base_class;
      for (std::size_t r = 0; r < config.regions.size(); ++r)
        if (InRegion(config.regions[r], h.x_m(i), h.y_m(j))) c = region_class[r];
      class_index[h.Index(i, j)] = static_cast<std::uint8_t>(c);
    }

  // Which classes the layout holds, and the one with the most cells (the base, usually).
  std::array<std::size_t, core::kSurfaceClassCount> class_cells{};
  for (std::size_t k = 0; k < cells; ++k) ++class_cells[class_index[k]];
  const int largest = static_cast<int>(std::max_element(class_cells.begin(), class_cells.end()) -
                                       class_cells.begin());

  // Colour texture shared by all classes: unit-RMS fBm, H = 0.4, 5 cm correlation. It,
  // its expected variance and the largest class's ground fBm are independent syntheses:
  // made side by side on two cores (the same fields as one after the other).
  const FbmSpec texture_spec{h.nx, h.ny, h.cell_m, 0.4, 1.0, 0.05};
  SurfaceContext context{&config.base, seed, nullptr, config.tile_elements_above_m2};
  std::vector<float> texture, largest_ground;
  double texture_variance = 0.0;
  tbb::parallel_invoke(
      [&] { texture = SynthesizeFbm(texture_spec, StreamSeed(seed, Stream::kTerrainTexture)); },
      [&] { texture_variance = ExpectedFbmVariance(texture_spec); },
      [&] { largest_ground = SynthesizeGround(static_cast<SurfaceClass>(largest), context, h); });
  const float texture_rms = static_cast<float>(std::sqrt(std::max(1e-12, texture_variance)));
  for (float& v : texture) v /= texture_rms;
  context.texture = &texture;

  // A heightmap gives the base heights; every class adds its own relief on top.
  if (config.base.type == TerrainSurface::kHeightmap) LoadHeightmap(config, t);
  std::vector<std::uint8_t> mask;
  AssignOnHugePages(mask, cells, std::uint8_t{0});
  for (int c = 0; c < core::kSurfaceClassCount; ++c) {
    if (class_cells[c] == 0) continue;
    for (std::size_t k = 0; k < cells; ++k) mask[k] = class_index[k] == c;
    SurfaceContext class_context = context;
    if (c == largest) class_context.ground = &largest_ground;
    GenerateSurface(static_cast<SurfaceClass>(c), class_context, mask, t);
    if (c == largest) std::vector<float>().swap(largest_ground);
  }
  return t;
}

namespace {

constexpr std::string_view kTerrainTag = "roughscan terrain v1\n";

// Appends trivially copyable values and vectors of them (a vector: its length, then its
// elements) to a byte string.
class ByteWriter {
 public:
  template <class T>
  void Put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    out.append(reinterpret_cast<const char*>(&value), sizeof value);
  }
  template <class T>
  void PutVector(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    Put(static_cast<std::uint64_t>(v.size()));
    if (!v.empty()) out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  std::string out;
};

// Reads what ByteWriter wrote; every read after the end fails (ok() false).
class ByteReader {
 public:
  explicit ByteReader(std::string_view bytes) : bytes_(bytes) {}
  template <class T>
  void Get(T& value) {
    if (!Take(sizeof value)) return;
    std::memcpy(&value, bytes_.data() + at_ - sizeof value, sizeof value);
  }
  template <class T>
  void GetVector(std::vector<T>& v) {
    std::uint64_t n = 0;
    Get(n);
    if (!ok_ || n > (bytes_.size() - at_) / sizeof(T)) {
      ok_ = false;
      return;
    }
    ReserveOnHugePages(v, static_cast<std::size_t>(n));
    v.resize(static_cast<std::size_t>(n));
    if (n == 0) return;  // an empty vector's data() may be null: no memcpy (UB even for 0 bytes)
    Take(v.size() * sizeof(T));
    std::memcpy(v.data(), bytes_.data() + at_ - v.size() * sizeof(T), v.size() * sizeof(T));
  }
  bool Tag(std::string_view tag) {
    if (!Take(tag.size())) return false;
    return ok_ = bytes_.substr(at_ - tag.size(), tag.size()) == tag;
  }
  bool ok() const { return ok_; }
  std::size_t at() const { return at_; }
  std::size_t size() const { return bytes_.size(); }

 private:
  bool Take(std::size_t n) {
    if (!ok_ || n > bytes_.size() - at_) return ok_ = false;
    at_ += n;
    return true;
  }
  std::string_view bytes_;
  std::size_t at_ = 0;
  bool ok_ = true;
};

void PutMesh(ByteWriter& w, const ElementMesh& m) {
  w.PutVector(m.vertices);
  w.PutVector(m.indices);
  w.PutVector(m.albedo);
  w.PutVector(m.surface);
}

void GetMesh(ByteReader& r, ElementMesh& m) {
  r.GetVector(m.vertices);
  r.GetVector(m.indices);
  r.GetVector(m.albedo);
  r.GetVector(m.surface);
}

}  // namespace

std::string SerializeTerrain(const Terrain& t) {
  ByteWriter w;
  w.out.append(kTerrainTag);
  w.Put(t.height.nx), w.Put(t.height.ny), w.Put(t.height.cell_m), w.Put(t.height.y0_m);
  w.PutVector(t.height.z);
  w.PutVector(t.surface);
  w.PutVector(t.albedo);
  PutMesh(w, t.elements);
  w.Put(t.tile_size_m);
  w.Put(static_cast<std::uint64_t>(t.tiles.size()));
  for (const ElementMesh& m : t.tiles) PutMesh(w, m);
  w.Put(static_cast<std::uint64_t>(t.instances.size()));
  for (const TileInstance& in : t.instances)
    w.Put(in.tile), w.Put(in.x_m), w.Put(in.y_m), w.Put(in.z_m), w.Put(in.quarter_turns);
  w.Put(static_cast<std::uint64_t>(w.out.size() + sizeof(std::uint64_t)));
  return std::move(w.out);
}

std::optional<Terrain> DeserializeTerrain(std::string_view bytes) {
  ByteReader r(bytes);
  if (!r.Tag(kTerrainTag)) return std::nullopt;
  Terrain t;
  Heightfield& h = t.height;
  r.Get(h.nx), r.Get(h.ny), r.Get(h.cell_m), r.Get(h.y0_m);
  r.GetVector(h.z);
  r.GetVector(t.surface);
  r.GetVector(t.albedo);
  GetMesh(r, t.elements);
  r.Get(t.tile_size_m);
  std::uint64_t tiles = 0;
  r.Get(tiles);
  for (std::uint64_t k = 0; r.ok() && k < tiles; ++k) GetMesh(r, t.tiles.emplace_back());
  std::uint64_t instances = 0;
  r.Get(instances);
  for (std::uint64_t k = 0; r.ok() && k < instances; ++k) {
    TileInstance& in = t.instances.emplace_back();
    r.Get(in.tile), r.Get(in.x_m), r.Get(in.y_m), r.Get(in.z_m), r.Get(in.quarter_turns);
  }
  std::uint64_t size = 0;
  r.Get(size);
  // The sizes must agree with each other and with the byte count written last.
  const std::size_t cells = static_cast<std::size_t>(std::max(h.nx, 0)) * std::max(h.ny, 0);
  if (!r.ok() || r.at() != r.size() || size != r.size() || h.nx < 2 || h.ny < 2 ||
      h.z.size() != cells || t.surface.size() != cells || t.albedo.size() != 3 * cells)
    return std::nullopt;
  // Every index in range (the meshes go to Embree as they are).
  const auto mesh_ok = [](const ElementMesh& m) {
    const std::size_t triangles = m.indices.size() / 3, vertices = m.vertices.size() / 3;
    if (m.indices.size() % 3 || m.vertices.size() % 3 || m.albedo.size() != 3 * triangles ||
        m.surface.size() != triangles)
      return false;
    return std::all_of(m.indices.begin(), m.indices.end(),
                       [&](std::uint32_t i) { return i < vertices; });
  };
  if (!mesh_ok(t.elements) || !std::all_of(t.tiles.begin(), t.tiles.end(), mesh_ok) ||
      !std::all_of(t.instances.begin(), t.instances.end(),
                   [&](const TileInstance& in) { return in.tile < t.tiles.size(); }))
    return std::nullopt;
  return t;
}

}  // namespace roughscan::sim
