#include "app/verb_analyze.hpp"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string.h>  // memrchr (GNU)
#include <iostream>
#include <limits>
#include <memory>
#include <new>
#include <optional>
#include <span>
#include <sstream>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/profile_parameters_json.hpp"
#include "app/verbs.hpp"
#include "core/base/lanes.hpp"
#include "core/base/math.hpp"
#include "core/measure/large_buffer.hpp"
#include "core/measure/multiscale_variance.hpp"
#include "core/measure/noise_floor.hpp"

namespace roughscan::app {

namespace {

using core::kNaN;  // core/base/math.hpp

// Splits one CSV line on commas (no quoting: the columns are numbers), trimming blanks and
// a trailing carriage return.
std::vector<std::string> SplitFields(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) {
    const auto b = field.find_first_not_of(" \t\r");
    const auto e = field.find_last_not_of(" \t\r");
    fields.push_back(b == std::string::npos ? std::string() : field.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

// `text` without leading and trailing blanks, tabs and carriage returns.
std::string_view Trim(std::string_view text) {
  const auto b = text.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = text.find_last_not_of(" \t\r");
  return text.substr(b, e - b + 1);
}

// A number, or NaN for an empty field or "nan" (any case); `ok` false when the field is
// not a finite number (trailing characters, out of range, inf).
double ParseNumber(std::string_view text, bool& ok) {
  ok = true;
  if (text.empty()) return kNaN;
  if (text.size() == 3 && (text[0] | 0x20) == 'n' && (text[1] | 0x20) == 'a' &&
      (text[2] | 0x20) == 'n')
    return kNaN;
  // from_chars takes no leading '+', strtod did: keep accepting it.
  if (text.front() == '+' && text.size() > 1 && text[1] != '-') text.remove_prefix(1);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v)) ok = false;
  return v;
}

std::string Where(const std::string& path, std::size_t line) {
  return path + ":" + std::to_string(line);
}

// The whole text of a profile file, mapped (a regular file) or read in blocks (standard
// input, from where it stands, and pipes), without copying it again; from a descriptor the
// caller opened and closes.
class ProfileText {
 public:
  ProfileText(int fd, const std::string& path) {
    struct stat st {};
    if (fd != STDIN_FILENO && ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
      void* p = ::mmap(nullptr, static_cast<std::size_t>(st.st_size), PROT_READ,
                       MAP_PRIVATE | MAP_POPULATE, fd, 0);
      if (p != MAP_FAILED) {
        map_ = static_cast<const char*>(p);
        map_size_ = static_cast<std::size_t>(st.st_size);
        ::madvise(p, map_size_, MADV_SEQUENTIAL);
        return;
      }
    }
    // Not mappable: read(2) in blocks.
    char block[1 << 16];
    for (;;) {
      const ssize_t n = ::read(fd, block, sizeof block);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0)
        throw InputError(path + ": read error (" + std::string(std::strerror(errno)) + ")");
      if (n == 0) break;
      read_.append(block, static_cast<std::size_t>(n));
    }
  }
  ~ProfileText() {
    if (map_) ::munmap(const_cast<char*>(map_), map_size_);
  }
  ProfileText(const ProfileText&) = delete;
  ProfileText& operator=(const ProfileText&) = delete;
  std::string_view view() const { return map_ ? std::string_view(map_, map_size_) : read_; }

 private:
  const char* map_ = nullptr;
  std::size_t map_size_ = 0;
  std::string read_;
};

// An open file descriptor, closed at the end of its scope (standard input is left open).
class OpenFile {
 public:
  explicit OpenFile(const std::string& path)
      : fd_(path == "-" ? STDIN_FILENO : ::open(path.c_str(), O_RDONLY | O_CLOEXEC)) {
    if (fd_ < 0) throw MissingFileError(path + ": cannot open profile file");
    // A folder opens for reading, and its first read fails with EISDIR ("read error").
    struct stat st {};
    if (fd_ != STDIN_FILENO && ::fstat(fd_, &st) == 0 && S_ISDIR(st.st_mode)) {
      ::close(fd_);
      throw InputError(path + ": is a folder, not a profile file (a CSV of x,z columns)");
    }
  }
  ~OpenFile() {
    if (fd_ != STDIN_FILENO) ::close(fd_);
  }
  OpenFile(const OpenFile&) = delete;
  OpenFile& operator=(const OpenFile&) = delete;
  int fd() const { return fd_; }

 private:
  int fd_;
};

// Whether x is strictly increasing or strictly decreasing throughout (no NaN among it) and
// some z is finite: CheckSamples's common case, in one pass of lanes without branches.
ROUGHSCAN_LANE_FUNCTION bool PlainlyMonotonic(const double* x, const double* z, std::size_t n) {
  if (n < 2 + core::kLanes) return false;
  using core::LaneMask;
  using core::Lanes;
  using core::LoadLanes;
  LaneMask increasing = LaneMask{} - 1, decreasing = increasing, height = LaneMask{};
  std::size_t i = 1;
  for (; i + core::kLanes <= n; i += core::kLanes) {
    const Lanes a = LoadLanes(x + i - 1), b = LoadLanes(x + i);
    increasing &= b > a;
    decreasing &= b < a;
    height |= core::FiniteLanes(LoadLanes(z + i));
  }
  bool up = true, down = true, any = std::isfinite(z[0]);
  for (int l = 0; l < core::kLanes; ++l) {
    up = up && increasing[l] != 0;
    down = down && decreasing[l] != 0;
    any = any || height[l] != 0;
  }
  for (; i < n; ++i) {
    up = up && x[i] > x[i - 1];
    down = down && x[i] < x[i - 1];
    any = any || std::isfinite(z[i]);
  }
  return (up || down) && any;
}

// The samples with finite x and z, counted in lanes.
ROUGHSCAN_LANE_FUNCTION std::size_t CountValid(const double* x, const double* z, std::size_t n) {
  using core::Lanes;
  const Lanes zero = core::Broadcast(0.0), one = core::Broadcast(1.0);
  Lanes count = zero;
  std::size_t i = 0;
  for (; i + core::kLanes <= n; i += core::kLanes)
    count += core::Select(
        core::FiniteLanes(core::LoadLanes(x + i)) & core::FiniteLanes(core::LoadLanes(z + i)), one,
        zero);
  std::size_t valid = static_cast<std::size_t>(core::SumLanes(count));
  for (; i < n; ++i) valid += std::isfinite(x[i]) && std::isfinite(z[i]);
  return valid;
}

// Throws unless the finite x of the profile are strictly monotonic (one direction) and at
// least one height is finite. `where(i)` names sample i as the start of an error line
// ("file:line" or "name[i]"), `ref(i)` inside one ("line N" or "sample i"); both are only
// called to build the message.
template <class Where, class Ref>
void CheckSamples(std::span<const double> x_m, std::span<const double> z_m, const Where& where,
                  const Ref& ref, const std::string& path) {
  if (PlainlyMonotonic(x_m.data(), z_m.data(), x_m.size())) return;  // else find the fault
  int direction = 0;
  double previous = kNaN;
  std::size_t previous_i = 0;
  bool any_height = false;
  for (std::size_t i = 0; i < x_m.size(); ++i) {
    any_height = any_height || std::isfinite(z_m[i]);
    const double x = x_m[i];
    if (!std::isfinite(x)) continue;
    if (std::isfinite(previous)) {
      if (x == previous)
        throw InputError(where(i) + ": x_m " + nlohmann::json(x).dump() + " repeats " +
                         ref(previous_i) + "; x must be strictly monotonic");
      const int d = x > previous ? 1 : -1;
      if (direction != 0 && d != direction)
        throw InputError(where(i) + ": x_m " + nlohmann::json(x).dump() +
                         (direction > 0 ? " decreases" : " increases") + " after " +
                         nlohmann::json(previous).dump() + " (" + ref(previous_i) +
                         "); x must be strictly monotonic");
      direction = d;
    }
    previous = x;
    previous_i = i;
  }
  if (!any_height)
    throw InputError(path + ": no finite z_m among " + std::to_string(z_m.size()) +
                     " samples (all empty or nan)");
}

// Blanks a CSV field may carry around its text.
bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

// Powers of ten, exact as integers (to 10^16) and as doubles (to 10^22, Clinger's bound).
constexpr std::uint64_t kPow10U64[] = {
    1,           10,           100,           1000,           10000,           100000,
    1000000,     10000000,     100000000,     1000000000,     10000000000,     100000000000,
    1000000000000, 10000000000000, 100000000000000, 1000000000000000, 10000000000000000};
constexpr double kPow10Double[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                          1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                          1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

// The run of ASCII digits at the start of the eight bytes at p (all readable): how many
// (0..8), and their value in `value`. Eight bytes at once (a little-endian word): a byte is a
// digit when neither adding 0x46 nor subtracting 0x30 sets its top bit; the lowest flagged byte
// ends the run, which no carry or borrow from a lower (digit) byte can hide. The run's digit
// values, moved to the word's top bytes (leading zeros below), are combined in three
// multiplications: pairs, then fours, then the eight.
[[gnu::always_inline]] inline int DigitRun8(const char* p, std::uint64_t& value) {
  std::uint64_t v;
  std::memcpy(&v, p, sizeof v);
  const std::uint64_t flags =
      ((v + 0x4646464646464646) | (v - 0x3030303030303030)) & 0x8080808080808080;
  const int n = flags ? __builtin_ctzll(flags) / 8 : 8;
  if (n == 0) {
    value = 0;
    return 0;
  }
  std::uint64_t d = v - 0x3030303030303030;
  if (n < 8) d = (d & ((std::uint64_t{1} << (8 * n)) - 1)) << (8 * (8 - n));
  d = d * 10 + (d >> 8);  // each byte pair: 10 a + b
  d = (((d & 0x000000FF000000FF) * (100 + (std::uint64_t{1000000} << 32))) +
       (((d >> 16) & 0x000000FF000000FF) * (1 + (std::uint64_t{10000} << 32)))) >>
      32;
  value = d;
  return n;
}

// DigitRun8, with a single digit (the common integer part of an exponent form, 6.374e-05, and
// the ninth fraction digit of %.9e) told at once from the two bytes at p: the same count and
// value. The branch is predictable where a column keeps its format, so the next field's
// position need not wait for the digit-run arithmetic.
[[gnu::always_inline]] inline int DigitRun(const char* p, std::uint64_t& value) {
  const unsigned d0 = static_cast<unsigned char>(p[0]) - unsigned{'0'};
  const unsigned d1 = static_cast<unsigned char>(p[1]) - unsigned{'0'};
  if (d0 < 10 && d1 >= 10) {
    value = d0;
    return 1;
  }
  return DigitRun8(p, value);
}

// Appends the digits at q to `mantissa` (mantissa 10^k + their value, wrapping beyond 2^64:
// the caller rejects more than 19 digits), counting them in `digits`; returns their end.
[[gnu::always_inline]] inline const char* ReadDigits(const char* q, const char* end,
                                                     std::uint64_t& mantissa, int& digits) {
  if constexpr (std::endian::native == std::endian::little) {
    while (end - q >= 8) {
      std::uint64_t run = 0;
      const int n = DigitRun8(q, run);
      mantissa = mantissa * kPow10U64[n] + run;
      q += n;
      digits += n;
      if (n < 8) return q;
    }
  }
  for (; q < end && *q >= '0' && *q <= '9'; ++q, ++digits) mantissa = mantissa * 10 + (*q - '0');
  return q;
}

// A plain decimal number d1 d2 ... [. ...] [e[+-]k] with at most 19 significant digits at
// `q`: when its digits form an integer M < 2^53 and its power of ten |p| <= 22, M and 10^|p|
// are exact doubles and one multiplication or division rounds correctly, so the value is
// exactly what from_chars gives (Clinger's fast path). Returns the end of the number, or
// nullptr when the text is not such a number (then from_chars decides).
const char* ParseSimpleDecimal(const char* q, const char* end, double& value) {
  const bool negative = q < end && *q == '-';
  q += negative;
  std::uint64_t mantissa = 0;
  int digits = 0, exponent = 0;
  q = ReadDigits(q, end, mantissa, digits);
  if (q < end && *q == '.') {
    const char* fraction = ++q;
    q = ReadDigits(q, end, mantissa, digits);
    exponent -= static_cast<int>(q - fraction);
  }
  if (digits == 0 || digits > 19) return nullptr;
  if (q < end && (*q == 'e' || *q == 'E')) {
    const char* e = q + 1;
    const bool e_negative = e < end && *e == '-';
    e += e_negative || (e < end && *e == '+');
    int k = 0, e_digits = 0;
    for (; e < end && *e >= '0' && *e <= '9' && e_digits < 4; ++e, ++e_digits)
      k = k * 10 + (*e - '0');
    if (e_digits == 0 || (e < end && *e >= '0' && *e <= '9')) return nullptr;
    exponent += e_negative ? -k : k;
    q = e;
  }
  if (mantissa > (std::uint64_t{1} << 53) || exponent < -22 || exponent > 22) return nullptr;
  const double m = static_cast<double>(mantissa);
  value = exponent < 0 ? m / kPow10Double[-exponent] : m * kPow10Double[exponent];
  if (negative) value = -value;
  return q;
}

// The common field, [-]d..d[.d..d][(e|E)[+-]d[d[d]]] (at most 7 integer digits, 15
// fraction digits) ended by ',' or '\n' without blanks, parsed in one go with the digit runs
// above and Clinger's rule of ParseSimpleDecimal: the same value. False for anything else (the
// general path of ParseField decides). Reads at most 40 bytes from f, which must be readable.
[[gnu::always_inline]] inline bool ParseCommonField(const char*& f, double& value) {
  const char* q = f;
  const bool negative = *q == '-';
  q += negative;
  std::uint64_t mantissa = 0, run = 0;
  int n = DigitRun(q, mantissa);
  if (n == 8) return false;
  q += n;
  int digits = n, exponent = 0;
  if (*q == '.') {
    ++q;
    for (int k = 0; k < 2; ++k) {
      n = DigitRun(q, run);
      mantissa = mantissa * kPow10U64[n] + run;
      q += n;
      digits += n;
      exponent -= n;
      if (n < 8) break;
      if (k == 1) return false;
    }
  }
  if (digits == 0 || digits > 19) return false;
  if ((*q | 0x20) == 'e') {
    const char* e = q + 1;
    const bool e_negative = *e == '-';
    e += e_negative || *e == '+';
    int k = 0, e_digits = 0;
    for (; e_digits < 3 && *e >= '0' && *e <= '9'; ++e, ++e_digits) k = k * 10 + (*e - '0');
    if (e_digits == 0 || (*e >= '0' && *e <= '9')) return false;
    exponent += e_negative ? -k : k;
    q = e;
  }
  if ((*q != ',' && *q != '\n') || mantissa > (std::uint64_t{1} << 53) || exponent < -22 ||
      exponent > 22)
    return false;
  const double m = static_cast<double>(mantissa);
  const double v = exponent < 0 ? m / kPow10Double[-exponent] : m * kPow10Double[exponent];
  value = negative ? -v : v;
  f = q;
  return true;
}

// Parses the CSV field starting at `f` (up to its ',' or '\n') as ParseNumber does its
// trimmed text, moving `f` to the field's end; false when it is not a number. The common
// case (a plain number) is parsed in place by from_chars, without finding the field's end
// first.
bool ParseField(const char*& f, const char* end, double& value) {
  const char* start = f;
  while (f < end && IsBlank(*f)) ++f;
  const char* q = f;
  if (q < end && *q == '+' && q + 1 < end && q[1] != '-') ++q;  // as ParseNumber
  const bool plain = q < end && ((*q >= '0' && *q <= '9') || *q == '-' || *q == '.');
  if (plain) {
    const char* stop = ParseSimpleDecimal(q, end, value);
    std::errc ec{};
    if (!stop) {
      const auto r = std::from_chars(q, end, value);
      stop = r.ptr;
      ec = r.ec;
    }
    const char* after = stop;
    while (after < end && IsBlank(*after)) ++after;
    if (ec == std::errc() && std::isfinite(value) &&
        (after == end || *after == ',' || *after == '\n')) {
      f = after;
      return true;
    }
  }
  // Anything else (empty, nan, a bad number): the trimmed field through ParseNumber.
  f = start;
  while (f < end && *f != ',' && *f != '\n') ++f;
  bool ok = true;
  value = ParseNumber(Trim(std::string_view(start, f - start)), ok);
  return ok;
}

// The line number of data row `row` (0-based) of a CSV whose rows start at `pos` on line
// `line_no` + 1, skipping blank lines and comments as the parser does (error messages only).
std::size_t LineOfRow(std::string_view text, std::size_t pos, std::size_t line_no,
                      std::size_t row) {
  std::size_t seen = 0;
  while (pos < text.size()) {
    const std::size_t nl = std::min(text.find('\n', pos), text.size());
    ++line_no;
    const std::string_view line = Trim(text.substr(pos, nl - pos));
    if (!line.empty() && line.front() != '#' && seen++ == row) return line_no;
    pos = nl + 1;
  }
  return line_no;
}

// One profile's result as the verb's JSON object: the one place its sections are put
// together (a further per-profile section is one more key here; the CSV table takes its
// columns from this object).
nlohmann::json ResultJson(const std::string& path, std::span<const double> x_m,
                          std::span<const double> z_m, core::Detrend detrend,
                          const core::ProfileSummary& summary) {
  const core::MultiscaleResult& result = summary.multiscale;
  const core::HeightNoise& noise = summary.noise;
  const std::vector<core::ScaleRoughness>& roughness = summary.scales;
  const std::size_t valid = CountValid(x_m.data(), z_m.data(), x_m.size());
  nlohmann::json doc;
  doc["profile"] = path;
  doc["detrend"] = std::string(core::ChoiceName(detrend));
  doc["samples"] = x_m.size();
  doc["valid_samples"] = valid;
  doc["dx_m"] = NumberOrNull(result.dx_m);
  doc["scales_m"] = result.scales_m;
  doc["variance_m2"] = nlohmann::json::array();
  doc["std_m"] = nlohmann::json::array();
  for (double v : result.variance_m2) {
    doc["variance_m2"].push_back(NumberOrNull(v));
    doc["std_m"].push_back(NumberOrNull(std::sqrt(v)));
  }
  doc["windows"] = result.windows;
  doc["window_samples"] = result.samples;
  // Noise floor, corrected std and 95 % intervals (core/measure/noise_floor.hpp).
  doc["height_noise_std_m"] = NumberOrNull(std::sqrt(noise.variance_m2));
  const auto pair = [](double lo, double hi) {
    return nlohmann::json::array({NumberOrNull(lo), NumberOrNull(hi)});
  };
  for (const char* key : {"noise_floor_std_m", "corrected_std_m", "std_ci95_m",
                          "corrected_std_ci95_m", "corrected_upper_bound"})
    doc[key] = nlohmann::json::array();
  for (const core::ScaleRoughness& r : roughness) {
    doc["noise_floor_std_m"].push_back(NumberOrNull(r.noise_floor_std_m));
    doc["corrected_std_m"].push_back(NumberOrNull(r.corrected_std_m));
    doc["std_ci95_m"].push_back(pair(r.std_ci_low_m, r.std_ci_high_m));
    doc["corrected_std_ci95_m"].push_back(pair(r.corrected_ci_low_m, r.corrected_ci_high_m));
    doc["corrected_upper_bound"].push_back(r.upper_bound);
  }
  return doc;
}

// Shortest round-trip text of a number, empty for NaN (the CSV's missing value).
std::string CsvNumber(double v) {
  if (!std::isfinite(v)) return "";
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : std::string();
}

}  // namespace

namespace {
// Which fields of a row are wanted, and how many a row has (the header's).
struct RowLayout {
  int x_col = -1, z_col = -1;
  std::size_t field_count = 0;
};

// Rows of one shape, parsed by a plan (x86-64, where SSE2 is). A row's shape is its first 32
// bytes with every digit replaced by '0'. Rows of a column written with one format mostly share
// their shape (the digits change; a sign, an exponent's sign or an integer digit more changes
// it). For a row that is plain (PlanOfRow below), the plan holds its shape and where each
// wanted field's digits, point and exponent are; a later row of the same shape is then parsed
// from those positions, without scanning its bytes: one comparison of 32 bytes, a few digit
// words and Clinger's rule (as ParseCommonField: the same value as from_chars). Any other row,
// or one whose mantissa or exponent breaks Clinger's bounds, takes the general parse.
#if defined(__SSE2__)
#define ROUGHSCAN_ROW_PLANS 1
#else
#define ROUGHSCAN_ROW_PLANS 0
#endif

#if ROUGHSCAN_ROW_PLANS
// Where one wanted field's parts are, as offsets from the row's start.
struct FieldPlan {
  bool negative = false, exponent_negative = false;
  int integer_at = 0, integer_digits = 0;    // the digits before the point
  int fraction_at = 0, fraction_digits = 0;  // after it
  int exponent_at = 0, exponent_digits = 0;  // after e[+-] (0 digits: no exponent)
  // For ParsePlannedRunAvx2, when the digits are at most 15 and span at most 16 bytes from
  // integer_at (`lanes`): the byte of those 16 for each of 16 digits, right-aligned, -1 for a
  // leading zero (pshufb's order).
  bool lanes = false;
  alignas(16) signed char shuffle[16] = {};
};

struct RowPlan {
  __m128i shape_lo, shape_hi;  // the row's first 32 bytes, digits as '0'
  std::uint32_t care = 0;      // the bytes of the row and its newline
  int length = 0;              // 0: no plan
  FieldPlan x, z;
};

// The 32 bytes at p with their digits as '0': (b & ~digit) | ('0' & digit).
[[gnu::always_inline]] inline void RowShape(const char* p, __m128i& lo, __m128i& hi) {
  const __m128i shift = _mm_set1_epi8(static_cast<char>(0x50));
  const __m128i top = _mm_set1_epi8(static_cast<char>(0x8A));
  const __m128i zero_char = _mm_set1_epi8('0');
  const auto shape = [&](__m128i b) {
    // '0'..'9': b - '0' - 128, as a signed byte, below -118.
    const __m128i digit = _mm_cmplt_epi8(_mm_add_epi8(b, shift), top);
    return _mm_or_si128(_mm_andnot_si128(digit, b), _mm_and_si128(digit, zero_char));
  };
  lo = shape(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
  hi = shape(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16)));
}

// The value of the `length` (0..8) digits at p (8 bytes readable): moved to the word's top
// bytes (leading zeros below) and combined as DigitRun8 does. The bytes after them may be
// anything: a borrow of their subtraction only runs into the bytes above, shifted out.
[[gnu::always_inline]] inline std::uint64_t DigitsValue8(const char* p, int length) {
  if (length == 0) return 0;
  std::uint64_t v;
  std::memcpy(&v, p, sizeof v);
  std::uint64_t d = (v - 0x3030303030303030) << (8 * (8 - length));
  d = d * 10 + (d >> 8);
  d = (((d & 0x000000FF000000FF) * (100 + (std::uint64_t{1000000} << 32))) +
       (((d >> 16) & 0x000000FF000000FF) * (1 + (std::uint64_t{10000} << 32)))) >>
      32;
  return d;
}


// The `length` (0..16) digits at p (16 bytes readable).
[[gnu::always_inline]] inline std::uint64_t DigitsValue16(const char* p, int length) {
  if (length <= 8) return DigitsValue8(p, length);
  return DigitsValue8(p, 8) * kPow10U64[length - 8] + DigitsValue8(p + 8, length - 8);
}

// One planned field of the row at p; false when Clinger's rule does not hold for its digits.
[[gnu::always_inline]] inline bool PlannedField(const char* p, const FieldPlan& f, double& value) {
  const std::uint64_t mantissa =
      DigitsValue16(p + f.integer_at, f.integer_digits) * kPow10U64[f.fraction_digits] +
      DigitsValue16(p + f.fraction_at, f.fraction_digits);
  const int k = static_cast<int>(DigitsValue8(p + f.exponent_at, f.exponent_digits));
  const int exponent = (f.exponent_negative ? -k : k) - f.fraction_digits;
  if (mantissa > (std::uint64_t{1} << 53) || exponent < -22 || exponent > 22) return false;
  const double m = static_cast<double>(mantissa);
  const double v = exponent < 0 ? m / kPow10Double[-exponent] : m * kPow10Double[exponent];
  value = f.negative ? -v : v;
  return true;
}

// The row at p (64 bytes readable) by `plan`, when it has the plan's shape: its x, z and
// length with the newline; else 0.
[[gnu::always_inline]] inline int ParsePlannedRow(const char* p, const RowPlan& plan, double& x,
                                                  double& z) {
  __m128i lo, hi;
  RowShape(p, lo, hi);
  const std::uint32_t same =
      static_cast<std::uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(lo, plan.shape_lo))) |
      static_cast<std::uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(hi, plan.shape_hi))) << 16;
  if ((same & plan.care) != plan.care) return 0;
  if (!PlannedField(p, plan.x, x) || !PlannedField(p, plan.z, z)) return 0;
  return plan.length;
}

// The plan of a plain field [s, e) of the row at p: [-]d..d[.d..d][(e|E)[+-]d[d[d]]] with at
// most 16 digits either side of the point and 19 in all; false when it is not one.
inline bool PlanField(const char* p, int s, int e, FieldPlan& f) {
  const auto digit = [&](int i) { return p[i] >= '0' && p[i] <= '9'; };
  int i = s;
  f = FieldPlan{};
  f.negative = i < e && p[i] == '-';
  i += f.negative;
  f.integer_at = i;
  while (i < e && digit(i)) ++i;
  f.integer_digits = i - f.integer_at;
  f.fraction_at = i;
  if (i < e && p[i] == '.') {
    f.fraction_at = ++i;
    while (i < e && digit(i)) ++i;
    f.fraction_digits = i - f.fraction_at;
  }
  const int digits = f.integer_digits + f.fraction_digits;
  if (digits == 0 || digits > 19 || f.integer_digits > 16 || f.fraction_digits > 16) return false;
  f.exponent_at = i;
  if (i < e && (p[i] | 0x20) == 'e') {
    ++i;
    f.exponent_negative = i < e && p[i] == '-';
    i += i < e && (p[i] == '-' || p[i] == '+');
    f.exponent_at = i;
    while (i < e && digit(i)) ++i;
    f.exponent_digits = i - f.exponent_at;
    if (f.exponent_digits < 1 || f.exponent_digits > 3) return false;
  }
  if (i != e) return false;
  const int point = f.fraction_at - f.integer_at;  // the first fraction digit's byte
  f.lanes = digits <= 15 && point + f.fraction_digits <= 16;
  for (int j = 0; j < 16; ++j) {
    const int k = j - (16 - digits);  // the digit at byte j
    f.shuffle[j] = static_cast<signed char>(
        k < 0 ? -1 : k < f.integer_digits ? k : point + (k - f.integer_digits));
  }
  return true;
}

// The plan of the row at p (32 bytes readable) when it is plain: its newline within the first
// 32 bytes (a carriage return before it allowed), the layout's fields, and the wanted ones plain
// (PlanField); else plan.length = 0.
inline void PlanOfRow(const char* p, const RowLayout& layout, RowPlan& plan) {
  plan.length = 0;
  const char* nl = static_cast<const char*>(std::memchr(p, '\n', 32));
  if (!nl) return;
  const int length = static_cast<int>(nl - p);
  const int stop = length - static_cast<int>(length > 0 && p[length - 1] == '\r');
  int start = 0;
  std::size_t col = 0;
  for (;; ++col) {
    int finish = start;
    while (finish < stop && p[finish] != ',') ++finish;
    if (static_cast<int>(col) == layout.x_col && !PlanField(p, start, finish, plan.x)) return;
    if (static_cast<int>(col) == layout.z_col && !PlanField(p, start, finish, plan.z)) return;
    if (finish == stop) break;
    start = finish + 1;
  }
  if (col + 1 != layout.field_count) return;
  RowShape(p, plan.shape_lo, plan.shape_hi);
  plan.care = static_cast<std::uint32_t>((std::uint64_t{1} << (length + 1)) - 1);
  plan.length = length + 1;
}

// The value of the 1 to 3 exponent digits at p (0 for none).
[[gnu::always_inline]] inline int ExponentDigits(const char* p, int digits) {
  switch (digits) {
    case 0: return 0;
    case 1: return p[0] - '0';
    case 2: return (p[0] - '0') * 10 + (p[1] - '0');
    default: return (p[0] - '0') * 100 + (p[1] - '0') * 10 + (p[2] - '0');
  }
}

// The digits of a planned field starting at q, gathered by `order` (FieldPlan::shuffle) and
// combined in lanes: pairs, fours, eights.
__attribute__((target("avx2"), always_inline)) inline std::uint64_t PlannedMantissaAvx2(
    const char* q, __m128i order) {
  const __m128i d = _mm_shuffle_epi8(
      _mm_sub_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(q)), _mm_set1_epi8('0')),
      order);
  const __m128i fours =
      _mm_madd_epi16(_mm_maddubs_epi16(d, _mm_set1_epi16(0x010A)), _mm_set1_epi32(0x00010064));
  const __m128i eights =
      _mm_madd_epi16(_mm_packus_epi32(fours, fours), _mm_set1_epi32(0x00012710));
  return static_cast<std::uint64_t>(static_cast<std::uint32_t>(_mm_cvtsi128_si32(eights))) *
             100000000 +
         static_cast<std::uint32_t>(_mm_extract_epi32(eights, 1));
}

// The rows of plan's shape from p on, at most up to 64 bytes before `end`, with AVX2 (shape
// in one 32-byte comparison; each field's digits gathered by its shuffle and combined in
// lanes: pairs, fours, eights): the same values as ParsePlannedRow (at most 15 digits: the
// mantissa is below 2^53), written to xs, zs; stops at the first other row or one whose power
// of ten leaves Clinger's bound. Returns how many; p moves past them. Both fields need
// `lanes`.
__attribute__((target("avx2"))) std::size_t ParsePlannedRunAvx2(const char*& p,
                                                                 const char* const end,
                                                                 const RowPlan& plan,
                                                                 double* __restrict xs,
                                                                 double* __restrict zs) {
  const __m256i shape = _mm256_set_m128i(plan.shape_hi, plan.shape_lo);
  const __m256i shift = _mm256_set1_epi8(static_cast<char>(0x50));
  const __m256i top = _mm256_set1_epi8(static_cast<char>(0x8A));
  const __m256i zero_char = _mm256_set1_epi8('0');
  const FieldPlan& fx = plan.x;
  const FieldPlan& fz = plan.z;
  const __m128i x_order = _mm_load_si128(reinterpret_cast<const __m128i*>(fx.shuffle));
  const __m128i z_order = _mm_load_si128(reinterpret_cast<const __m128i*>(fz.shuffle));
  const auto value = [&](const FieldPlan& f, std::uint64_t m, int k, double& v) {
    const int exponent = (f.exponent_negative ? -k : k) - f.fraction_digits;
    if (exponent < -22 || exponent > 22) return false;
    const double d = static_cast<double>(m);
    const double r = exponent < 0 ? d / kPow10Double[-exponent] : d * kPow10Double[exponent];
    v = f.negative ? -r : r;
    return true;
  };
  std::size_t rows = 0;
  while (end - p >= 64) {
    const __m256i b = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
    const __m256i digit = _mm256_cmpgt_epi8(top, _mm256_add_epi8(b, shift));
    const std::uint32_t same = static_cast<std::uint32_t>(
        _mm256_movemask_epi8(_mm256_cmpeq_epi8(_mm256_blendv_epi8(b, zero_char, digit), shape)));
    if ((same & plan.care) != plan.care) break;
    double x, z;
    if (!value(fx, PlannedMantissaAvx2(p + fx.integer_at, x_order),
               ExponentDigits(p + fx.exponent_at, fx.exponent_digits), x) ||
        !value(fz, PlannedMantissaAvx2(p + fz.integer_at, z_order),
               ExponentDigits(p + fz.exponent_at, fz.exponent_digits), z))
      break;
    xs[rows] = x;
    zs[rows] = z;
    ++rows;
    p += plan.length;
  }
  return rows;
}

// Whether the processor has AVX2 (ParsePlannedRunAvx2).
bool HasAvx2() {
  static const bool has = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return has;
}
#endif

// Writes the rows of the lines in [p, end) to x[0 ..], z[0 ..] (room for one row per line) and
// returns how many, one scan in place: a row of the shape of one of the last two plain rows by
// its plan (a run of them by ParsePlannedRunAvx2 where there is AVX2), any other row field by
// field: each wanted field is parsed where it starts (ParseCommonField, else ParseField), the
// others are skipped to their comma; blank lines and comments (first non-blank character '#')
// are skipped. `line_no` counts the lines (it is line_no + 1 for the
// line at p); a fault names its place as where(line number), so the lines before p are
// counted only for an error message.
template <class Where>
std::size_t ParseRows(const char* p, const char* const end, const Where& where,
                      const RowLayout& layout, double* __restrict xs, double* __restrict zs,
                      std::size_t& line_no) {
  std::size_t rows = 0;
#if ROUGHSCAN_ROW_PLANS
  RowPlan plans[2];  // the last two shapes planned
  const bool avx2 = HasAvx2();
#endif
  while (p < end) {
#if ROUGHSCAN_ROW_PLANS
    if (avx2 && plans[0].length && plans[0].x.lanes && plans[0].z.lanes) {
      const std::size_t run = ParsePlannedRunAvx2(p, end, plans[0], xs + rows, zs + rows);
      rows += run;
      line_no += run;
      if (run) continue;
    }
    if (end - p >= 64) {
      double x = kNaN, z = kNaN;
      int length = ParsePlannedRow(p, plans[0], x, z);
      if (!length && plans[1].length && (length = ParsePlannedRow(p, plans[1], x, z)))
        std::swap(plans[0], plans[1]);
      if (length) {
        ++line_no;
        xs[rows] = x;
        zs[rows] = z;
        ++rows;
        p += length;
        continue;
      }
    }
    const char* const row_start = p;  // a new shape: planned after the general parse below
#endif
    ++line_no;
    const char* f = p;
    while (f < end && IsBlank(*f)) ++f;
    if (f == end || *f == '\n') {  // a blank line
      p = f + (f < end);
      continue;
    }
    if (*f == '#') {  // a comment: to the line's end
      p = std::find(f, end, '\n');
      p += p < end;
      continue;
    }
    double x = kNaN, z = kNaN;
    std::size_t fields = 0;
    for (;;) {
      const int col = static_cast<int>(fields++);
      if (col == layout.x_col || col == layout.z_col) {
        const bool is_x = col == layout.x_col;
        const char* start = f;
        double& value = is_x ? x : z;
        // The common field in place (ParseCommonField, inlined here), else ParseField.
        bool parsed = false;
        if constexpr (std::endian::native == std::endian::little)
          parsed = end - f >= 40 && ParseCommonField(f, value);
        if (!parsed && !ParseField(f, end, value)) {
          const char* stop = start;
          while (stop < end && *stop != ',' && *stop != '\n') ++stop;
          throw InputError(where(line_no) + ": " + (is_x ? "x_m" : "z_m") + " is not a number: '" +
                           std::string(Trim(std::string_view(start, stop - start))) + "'");
        }
      } else {
        while (f < end && *f != ',' && *f != '\n') ++f;
      }
      if (f == end || *f == '\n') break;
      ++f;  // the comma
    }
    p = f + (f < end);
    if (fields != layout.field_count)
      throw InputError(where(line_no) + ": expected " + std::to_string(layout.field_count) +
                       " fields like the header, got " + std::to_string(fields));
    xs[rows] = x;
    zs[rows] = z;
    ++rows;
#if ROUGHSCAN_ROW_PLANS
    if (end - row_start >= 64) {
      RowPlan plan;
      PlanOfRow(row_start, layout, plan);
      if (plan.length) {
        plans[1] = plans[0];
        plans[0] = plan;
      }
    }
#endif
  }
  return rows;
}

// Lines in [p, end): its newlines, plus one for a last line without one. 32 bytes at a time
// (GCC vector extension; an AVX2 clone where the processor has it): each byte's comparison
// (-1 or 0) is subtracted from a byte counter, emptied every 255 steps.
ROUGHSCAN_LANE_FUNCTION std::size_t CountLines(const char* p, const char* end) {
  typedef signed char Bytes __attribute__((vector_size(32)));
  const char* const start = p;
  std::size_t lines = 0;
  const Bytes newline = Bytes{} + '\n';
  while (end - p >= 32) {
    Bytes counts{};
    for (int step = 0; step < 255 && end - p >= 32; ++step, p += 32) {
      Bytes b;
      std::memcpy(&b, p, sizeof b);
      counts -= (b == newline);
    }
    for (int k = 0; k < 32; ++k) lines += static_cast<unsigned char>(counts[k]);
  }
  for (const char* q = p; q < end; ++q) lines += *q == '\n';
  return lines + (end > start && end[-1] != '\n');
}
}  // namespace

namespace {
// A profile CSV's header: the first line that is neither blank nor a comment ('#' first), naming
// the columns; line numbers count from 1.
struct CsvHeader {
  RowLayout layout;
  std::size_t rows_pos = 0;  // where the line after the header starts
  std::size_t line_no = 0;   // the header's line
};

// Finds the header at the start of `text`, the whole file or (`whole` false) its first bytes:
// then false when they end before the header's line does. Throws InputError for a file without
// a header line.
bool ParseHeader(std::string_view text, bool whole, const std::string& path, CsvHeader& header) {
  std::size_t pos = 0, line_no = 0;
  while (pos < text.size()) {
    const std::size_t found = text.find('\n', pos);
    if (found == std::string_view::npos && !whole) return false;
    const std::size_t nl = std::min(found, text.size());
    const std::string_view line = text.substr(pos, nl - pos);
    pos = std::min(nl + 1, text.size());
    ++line_no;
    if (Trim(line).empty() || Trim(line).front() == '#') continue;
    const auto fields = SplitFields(std::string(line));
    int x_col = -1, z_col = -1;
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (fields[i] == "x_m") x_col = static_cast<int>(i);
      if (fields[i] == "z_m") z_col = static_cast<int>(i);
    }
    if (x_col < 0 || z_col < 0)
      throw InputError(Where(path, line_no) + ": expected a header naming columns x_m,z_m, got '" +
                       std::string(line) + "'");
    header = {{x_col, z_col, fields.size()}, pos, line_no};
    return true;
  }
  if (!whole) return false;
  throw InputError(path + ": empty file, expected a header line 'x_m,z_m'");
}

// The parsed rows' checks: at least 3 rows, the order of x and a finite height (CheckSamples);
// `line_of(i)` gives row i's line, called only to name a fault.
template <class LineOf>
void CheckRows(const ProfileCsv& profile, const std::string& path, const LineOf& line_of) {
  if (profile.x_m.size() < 3)
    throw InputError(path + ": " + std::to_string(profile.x_m.size()) +
                     " samples after the header, need at least 3 rows of x_m,z_m");
  CheckSamples(
      profile.x_m, profile.z_m, [&](std::size_t i) { return Where(path, line_of(i)); },
      [&](std::size_t i) { return "line " + std::to_string(line_of(i)); }, path);
}

// The most rows `bytes` of a CSV can hold: a row has field_count - 1 commas and a newline (the
// last may lack it).
std::size_t MostRows(std::size_t bytes, const RowLayout& layout) {
  return bytes / layout.field_count + 1;
}

// Bytes read at a time from a profile file (ReadProfileFile): the buffer stays in the
// processor's cache, and no page of the file is mapped. Mapping a file of 1e7 rows (280 MB)
// with MAP_POPULATE and unmapping it cost twice the CPU of reading it into this buffer.
constexpr std::size_t kReadBlockBytes = 256 << 10;
// The bytes in which the header is looked for first (else the whole text is parsed).
constexpr std::size_t kHeaderBytes = 64 << 10;
// A block's storage, left unwritten until read into.
using ReadBuffer = std::vector<char, UninitialisedAllocator<char>>;

// Reads bytes [begin, end) of `fd` in blocks into `buffer` and calls chunk(p, e) on each
// block's whole lines (the last chunk may end without a newline); a line longer than the
// buffer doubles it. Throws InputError naming `path` when the file cannot be read to `end`.
template <class Chunk>
void ForEachBlockOfLines(int fd, std::size_t begin, std::size_t end, ReadBuffer& buffer,
                         const std::string& path, const Chunk& chunk) {
  if (buffer.size() < kReadBlockBytes) buffer.resize(kReadBlockBytes);
  std::size_t carry = 0, offset = begin;  // carry: the start of a line, moved to the front
  while (offset < end) {
    if (carry == buffer.size()) buffer.resize(2 * buffer.size());
    const std::size_t want = std::min(buffer.size() - carry, end - offset);
    const ssize_t n = ::pread(fd, buffer.data() + carry, want, static_cast<off_t>(offset));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      throw InputError(path + ": read error (" +
                       (n < 0 ? std::string(std::strerror(errno)) : "the file ended early") + ")");
    offset += static_cast<std::size_t>(n);
    const std::size_t length = carry + static_cast<std::size_t>(n);
    const char* data = buffer.data();
    if (offset == end) {
      chunk(data, data + length);
      return;
    }
    const void* last = ::memrchr(data, '\n', length);
    if (!last) {
      carry = length;
      continue;
    }
    const std::size_t whole = static_cast<std::size_t>(static_cast<const char*>(last) - data) + 1;
    chunk(data, data + whole);
    carry = length - whole;
    std::memmove(buffer.data(), data + whole, carry);
  }
}

// ReadProfileCsv for the regular file `fd` of `size` bytes; nullopt when its header is not
// within the first kHeaderBytes or the columns cannot be reserved for the most rows (then the
// caller parses the whole text, its rows counted first). The rows are read in blocks
// (ForEachBlockOfLines) and parsed into columns reserved for the most rows the file can hold
// (address space only: ProfileColumn leaves them unwritten), so no page is touched twice and the
// file is not mapped. One thread: a second one, parsing the second half, first had to read the
// first half again to count its lines, which cost more CPU than it saved wall time
// (docs/roughness.md). An order fault's line is found by reading the file again.
std::optional<ProfileCsv> ReadProfileFile(int fd, std::size_t size, const std::string& path) {
  ReadBuffer start(std::min(size, kHeaderBytes));
  for (std::size_t got = 0; got < start.size();) {
    const ssize_t n = ::pread(fd, start.data() + got, start.size() - got, static_cast<off_t>(got));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      throw InputError(path + ": read error (" +
                       (n < 0 ? std::string(std::strerror(errno)) : "the file ended early") + ")");
    got += static_cast<std::size_t>(n);
  }
  CsvHeader header;
  if (!ParseHeader(std::string_view(start.data(), start.size()), start.size() == size, path,
                   header))
    return std::nullopt;
  const RowLayout& layout = header.layout;
  const std::size_t begin = header.rows_pos;
  const std::size_t room = MostRows(size - begin, layout) + 1;
  ProfileCsv profile;
  try {
    for (auto* column : {&profile.x_m, &profile.z_m}) {
      core::ReserveLarge(*column, room);
      column->resize(room);
    }
  } catch (const std::bad_alloc&) {
    return std::nullopt;  // no address space for that many rows: count them first
  }
  double* const xs = profile.x_m.data();
  double* const zs = profile.z_m.data();
  const auto where = [&](std::size_t k) { return Where(path, header.line_no + k); };
  ReadBuffer buffer;
  std::size_t rows = 0, line_no = 0;
  ForEachBlockOfLines(fd, begin, size, buffer, path, [&](const char* p, const char* e) {
    rows += ParseRows(p, e, where, layout, xs + rows, zs + rows, line_no);
  });
  profile.x_m.resize(rows);
  profile.z_m.resize(rows);
  std::unique_ptr<ProfileText> text;  // read again to name an order fault's line
  CheckRows(profile, path, [&](std::size_t i) {
    if (!text) text = std::make_unique<ProfileText>(fd, path);
    return LineOfRow(text->view(), header.rows_pos, header.line_no, i);
  });
  return profile;
}
}  // namespace

namespace {
constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;
constexpr std::size_t kPageBytes = 4096;
std::size_t RoundUp(std::size_t v, std::size_t to) { return (v + to - 1) / to * to; }
}  // namespace

void* AllocateHugeAligned(std::size_t bytes) {
  const std::size_t length = RoundUp(bytes, kPageBytes);
  // Mapped 2 MiB longer, then the unaligned head and the tail are unmapped.
  void* raw = ::mmap(nullptr, length + kHugePageBytes, PROT_READ | PROT_WRITE,
                     MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
  if (raw == MAP_FAILED) throw std::bad_alloc();
  const auto start = reinterpret_cast<std::uintptr_t>(raw);
  const std::uintptr_t aligned = RoundUp(start, kHugePageBytes);
  if (aligned > start) ::munmap(raw, aligned - start);
  const std::size_t tail = start + length + kHugePageBytes - (aligned + length);
  if (tail > 0) ::munmap(reinterpret_cast<void*>(aligned + length), tail);
#ifdef MADV_HUGEPAGE
  ::madvise(reinterpret_cast<void*>(aligned), length, MADV_HUGEPAGE);
#endif
  return reinterpret_cast<void*>(aligned);
}

void FreeHugeAligned(void* p, std::size_t bytes) noexcept {
  ::munmap(p, RoundUp(bytes, kPageBytes));
}

ProfileCsv ParseProfileCsv(std::string_view text, const std::string& path) {
  CsvHeader header;
  ParseHeader(text, true, path, header);
  const std::size_t pos = header.rows_pos, line_no = header.line_no;
  const RowLayout& layout = header.layout;

  // Rows, in place over the buffer, into arrays sized for one row per line (left
  // uninitialised: ProfileColumn), so no row is copied and no page is touched twice.
  ProfileCsv profile;
  const char* const p = text.data() + pos;
  const char* const end = text.data() + text.size();
  const std::size_t lines = CountLines(p, end);
  for (auto* column : {&profile.x_m, &profile.z_m}) {
    core::ReserveLarge(*column, lines);
    column->resize(lines);
  }
  std::size_t counted = 0;
  const std::size_t rows =
      ParseRows(p, end, [&](std::size_t k) { return Where(path, line_no + k); }, layout,
                profile.x_m.data(), profile.z_m.data(), counted);
  profile.x_m.resize(rows);
  profile.z_m.resize(rows);
  // The order checks; a fault names its line, found again only then.
  CheckRows(profile, path,
            [&](std::size_t i) { return LineOfRow(text, pos, line_no, i); });
  return profile;
}

void CheckProfileArrays(std::span<const double> x_m, std::span<const double> z_m,
                        const std::string& name) {
  if (x_m.size() != z_m.size())
    throw InputError(name + ": x_m has " + std::to_string(x_m.size()) + " samples but z_m has " +
                     std::to_string(z_m.size()));
  if (x_m.size() < 3)
    throw InputError(name + ": " + std::to_string(x_m.size()) + " samples, need at least 3");
  CheckSamples(
      x_m, z_m, [&](std::size_t i) { return name + "[" + std::to_string(i) + "]"; },
      [](std::size_t i) { return "sample " + std::to_string(i); }, name);
}

nlohmann::json AnalyzeProfile(const std::string& name, std::span<const double> x_m,
                              std::span<const double> z_m, core::MultiscaleVariance& kernel,
                              core::Detrend detrend, bool parameters) {
  // One pass: the variance per scale, the noise floor, the corrected std and the 95 %
  // intervals (core/measure/noise_floor.hpp).
  const core::ProfileSummary summary = core::SummariseProfile(kernel, x_m, z_m);
  const core::MultiscaleResult& result = summary.multiscale;
  // A scale narrower than 3 samples has no detrended variance (docs/design.md §5); a
  // profile shorter than the smallest window has none at any scale.
  for (std::size_t k = 0; k < result.scales_m.size(); ++k) {
    const double n = std::round(result.scales_m[k] / result.dx_m);
    if (std::isfinite(n) && n < 3)
      throw InputError(name + ": scale " + CsvNumber(result.scales_m[k]) + " m is " +
                       std::to_string(static_cast<long long>(n)) +
                       " sample(s) at the profile's spacing " + CsvNumber(result.dx_m) +
                       " m; each scale needs >= 3 samples (--scales-m)");
  }
  if (!result.scales_m.empty() && result.samples.front() == 0)
    throw InputError(
        name + ": " + std::to_string(x_m.size()) + " samples are fewer than the smallest window (" +
        CsvNumber(result.scales_m.front()) + " m at spacing " + CsvNumber(result.dx_m) + " m)");
  nlohmann::json doc = ResultJson(name, x_m, z_m, detrend, summary);
  if (parameters) AddProfileParametersJson(x_m, z_m, summary, doc);  // Ra, Rq, ..., Hurst
  return doc;
}

ProfileCsv ReadProfileCsv(const std::string& path) {
  const OpenFile file(path);
  struct stat st {};
  if (path != "-" && ::fstat(file.fd(), &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0)
    if (auto profile = ReadProfileFile(file.fd(), static_cast<std::size_t>(st.st_size), path))
      return std::move(*profile);
  // Standard input, a pipe, or a header beyond the first block: the whole text.
  const ProfileText text(file.fd(), path);
  return ParseProfileCsv(text.view(), path);
}

std::vector<double> ParseScalesList(const std::string& text) {
  std::vector<double> scales;
  for (const auto& field : SplitFields(text)) {
    bool ok = true;
    const double v = ParseNumber(field, ok);
    if (!ok || !(v > 0))
      throw InputError("--scales-m: each scale must be a number > 0 (metres), got '" + field + "'");
    if (!scales.empty() && !(v > scales.back()))
      throw InputError("--scales-m: scales must be strictly increasing, got '" + text + "'");
    scales.push_back(v);
  }
  if (scales.empty())
    throw InputError("--scales-m: expected A,B,... in metres, got '" + text + "'");
  return scales;
}

int RunAnalyze(const AnalyzeOptions& options, std::ostream& out) {
  const std::vector<double> scales =
      options.scales_m.empty()
          ? std::vector<double>(core::kDefaultScalesM.begin(), core::kDefaultScalesM.end())
          : options.scales_m;
  const core::Detrend detrend = options.detrend;
  if (options.profile_paths.empty()) throw InputError("analyze: no profile file given");
  core::MultiscaleVariance kernel(scales, detrend);

  // Every profile is read and checked before anything is printed.
  std::vector<nlohmann::json> docs;
  for (const std::string& path : options.profile_paths) {
    const ProfileCsv profile = ReadProfileCsv(path);
    docs.push_back(
        AnalyzeProfile(path, profile.x_m, profile.z_m, kernel, detrend, options.parameters));
  }

  if (options.format == AnalyzeFormat::kCsv) {
    out << "profile,detrend,scale_m,variance_m2,std_m,windows,window_samples,noise_floor_std_m,"
           "corrected_std_m,std_ci_low_m,std_ci_high_m,corrected_ci_low_m,corrected_ci_high_m,"
           "corrected_upper_bound\n";
    for (const auto& doc : docs)
      for (std::size_t k = 0; k < doc["scales_m"].size(); ++k) {
        const auto number = [&](const char* key) {
          const auto& v = doc[key][k];
          return v.is_number() ? CsvNumber(v.get<double>()) : std::string();
        };
        out << doc["profile"].get<std::string>() << ',' << doc["detrend"].get<std::string>() << ','
            << number("scales_m") << ',' << number("variance_m2") << ',' << number("std_m") << ','
            << doc["windows"][k].get<long long>() << ','
            << doc["window_samples"][k].get<long long>() << ',' << number("noise_floor_std_m")
            << ',' << number("corrected_std_m");
        for (const char* key : {"std_ci95_m", "corrected_std_ci95_m"})
          for (int end = 0; end < 2; ++end) {
            const auto& v = doc[key][k][end];
            out << ',' << (v.is_number() ? CsvNumber(v.get<double>()) : std::string());
          }
        out << ',' << (doc["corrected_upper_bound"][k].get<bool>() ? 1 : 0) << '\n';
      }
    return 0;
  }
  if (docs.size() == 1)
    out << docs.front().dump(2) << "\n";
  else
    out << nlohmann::json(docs).dump(2) << "\n";
  return 0;
}

void AddAnalyzeVerb(CLI::App& root, VerbAction& action) {
  auto* verb = root.add_subcommand(
      "analyze",
      "Multiscale detrended roughness of profile CSVs (columns x_m,z_m), as JSON or CSV");
  auto options = std::make_shared<AnalyzeOptions>();
  auto scales_text = std::make_shared<std::string>();
  auto format = std::make_shared<std::string>("json");
  verb->add_option("PROFILE", options->profile_paths,
                   "CSV files with a header naming x_m and z_m ('-': standard input)")
      ->required();
  verb->add_option("--scales-m", *scales_text,
                   "window widths in metres, comma separated (default 0.01,...,0.18)");
  auto detrend_text = std::make_shared<std::string>(core::ChoiceName(options->detrend));
  verb->add_option("--detrend", *detrend_text, "trend removed in each window")
      ->check(CLI::IsMember(core::ChoiceSpellings<core::Detrend>()));
  verb->add_option("--format", *format,
                   "json (one object per profile; an array for several) or csv (one row per "
                   "profile and scale)")
      ->check(CLI::IsMember({"json", "csv"}));
  verb->add_flag("--parameters", options->parameters,
                 "also the profile parameters Ra, Rq, Rsk, Rku, Rz, correlation length, PSD "
                 "slope and the scaling exponent (JSON; docs/roughness.md; FFTs of the whole "
                 "profile, about 0.7 s of CPU more at 1e6 samples)");
  verb->callback([options, scales_text, detrend_text, format, &action] {
    action = [options, scales_text, detrend_text, format] {
      if (!scales_text->empty()) options->scales_m = ParseScalesList(*scales_text);
      try {
        options->detrend = core::ParseChoiceOrThrow<core::Detrend>(*detrend_text, "detrend");
      } catch (const std::invalid_argument& e) {
        throw InputError(std::string("--detrend: ") + e.what());
      }
      options->format = *format == "csv" ? AnalyzeFormat::kCsv : AnalyzeFormat::kJson;
      return RunAnalyze(*options, std::cout);
    };
  });
}

}  // namespace roughscan::app
