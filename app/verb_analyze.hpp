// `roughscan analyze PROFILE.csv... [--scales-m A,B,...] [--detrend ls|huber|tukey|theil-sen]
// [--format json|csv]` (docs/design.md §7): the multiscale roughness of a user's own
// profiles, as JSON (or CSV) on stdout. Each CSV has a header naming the columns `x_m` and
// `z_m` (any order, other columns ignored); an empty field or `nan` is a missing sample;
// `-` reads standard input. A file is read in blocks (standard input whole) and parsed in
// place: rows of one shape by a plan (AVX2 where the processor has it), short decimals by an
// exact fast path, the rest with std::from_chars (docs/roughness.md, "analyze on long
// profiles").
#pragma once

#include <iosfwd>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/measure/multiscale_variance.hpp"

namespace roughscan::app {

// Storage of at least kHugeAlignedBytes, mapped on its own at a 2 MiB boundary and marked for
// transparent huge pages, so that filling it takes one fault per 2 MiB from its first byte (a
// malloc'ed block starts mid-page: its first up to 2 MiB were 4 KiB faults, each dear on a
// virtual machine). Throws std::bad_alloc when the address space is not there.
inline constexpr std::size_t kHugeAlignedBytes = std::size_t{4} << 20;
void* AllocateHugeAligned(std::size_t bytes);
void FreeHugeAligned(void* p, std::size_t bytes) noexcept;

// std::allocator, except that a new element is left uninitialised (resize does not write
// it), so a column sized for the most rows a file can hold costs address space only until
// its rows are written, and that a large block is huge-page aligned (AllocateHugeAligned).
template <class T>
struct UninitialisedAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = UninitialisedAllocator<U>;
  };
  UninitialisedAllocator() = default;
  template <class U>
  UninitialisedAllocator(const UninitialisedAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) {
    if (n >= kHugeAlignedBytes / sizeof(T) && n <= std::size_t(-1) / 2 / sizeof(T))
      return static_cast<T*>(AllocateHugeAligned(n * sizeof(T)));
    return std::allocator<T>::allocate(n);
  }
  void deallocate(T* p, std::size_t n) noexcept {
    if (n >= kHugeAlignedBytes / sizeof(T) && n <= std::size_t(-1) / 2 / sizeof(T))
      FreeHugeAligned(p, n * sizeof(T));
    else
      std::allocator<T>::deallocate(p, n);
  }
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};
using ProfileColumn = std::vector<double, UninitialisedAllocator<double>>;

struct ProfileCsv {
  ProfileColumn x_m;
  ProfileColumn z_m;
};

// Reads a profile CSV ("-": standard input). Throws InputError with one line naming
// `path`, the line and the fault: missing file, empty file, missing header, no samples,
// bad number, wrong field count, x not strictly monotonic (duplicated or out of order),
// no finite height.
ProfileCsv ReadProfileCsv(const std::string& path);
// The same on text already in memory; `name` is used in the error lines.
ProfileCsv ParseProfileCsv(std::string_view text, const std::string& name);

// The checks of a CSV's samples for arrays given in memory (the Python module): same
// lengths, at least 3 samples, finite x strictly monotonic, a finite height. Sample i is
// named `name[i]` in the InputError.
void CheckProfileArrays(std::span<const double> x_m, std::span<const double> z_m,
                        const std::string& name);

// One profile's multiscale roughness as the verb's JSON object (`profile` is `name`), with
// the verb's checks of the scales against the profile's spacing (InputError). `kernel`
// holds the scales and the detrender `detrend`; its storage is reused. With `parameters`
// the object also holds `profile_parameters` and `scaling_exponent` (Ra ... Hurst,
// core/measure/profile_parameters.hpp): several FFTs of the whole profile, so on request.
nlohmann::json AnalyzeProfile(const std::string& name, std::span<const double> x_m,
                              std::span<const double> z_m, core::MultiscaleVariance& kernel,
                              core::Detrend detrend, bool parameters = false);

enum class AnalyzeFormat { kJson, kCsv };

struct AnalyzeOptions {
  std::vector<std::string> profile_paths;  // one or more; "-" is standard input
  std::vector<double> scales_m;            // empty: the processing default (docs/roughness.md)
  core::Detrend detrend = core::kDefaultDetrend;
  AnalyzeFormat format = AnalyzeFormat::kJson;
  bool parameters = false;  // --parameters: Ra ... Hurst too (JSON only)
};

// Runs the verb: writes the JSON document (one profile: an object; several: an array of
// them, in argument order) or the CSV table to `out`; returns the exit code. Throws
// InputError for bad input, before anything is written.
int RunAnalyze(const AnalyzeOptions& options, std::ostream& out);

// Parses "A,B,..." (metres, each > 0, strictly increasing); throws InputError.
std::vector<double> ParseScalesList(const std::string& text);

}  // namespace roughscan::app
