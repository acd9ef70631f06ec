// `roughscan analyze`: the JSON agrees with the O(N·n) definition on the profile as read,
// and every kind of bad CSV is one line naming file:line and the fault.
#include "app/verb_analyze.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>

#include <unistd.h>

#include <gtest/gtest.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/verbs.hpp"
#include "core/measure/multiscale_variance.hpp"
#include "core/measure/noise_floor.hpp"

namespace roughscan::app {
namespace {

namespace fs = std::filesystem;

class AnalyzeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("roughscan_analyze_test_" +
            std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  // Runs the verb through CLI11 as main() would; returns the exit code, fills out/err.
  int Run(std::vector<std::string> args, std::string& out, std::string& err) {
    CLI::App root;
    VerbAction action;
    AddAnalyzeVerb(root, action);
    std::vector<const char*> argv{"roughscan", "analyze"};
    for (const auto& a : args) argv.push_back(a.c_str());
    try {
      root.parse(static_cast<int>(argv.size()), argv.data());
    } catch (const CLI::ParseError& e) {
      err = e.what();
      return 2;
    }
    std::ostringstream captured;
    auto* old = std::cout.rdbuf(captured.rdbuf());
    int code = 1;
    try {
      code = action();
    } catch (const InputError& e) {
      err = e.what();
      code = 2;
    }
    std::cout.rdbuf(old);
    out = captured.str();
    return code;
  }
  std::string ErrorOf(const std::string& csv_text, const std::string& name = "p.csv") {
    const std::string path = Write(name, csv_text);
    try {
      ReadProfileCsv(path);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  }
  fs::path dir_;
};

TEST_F(AnalyzeTest, JsonAgreesWithDefinitionOnProfileWithGaps) {
  std::mt19937_64 rng(123);
  std::normal_distribution<double> g(0.0, 0.0004);
  std::ostringstream csv;
  csv << "x_m,z_m\n";
  std::vector<double> x, z;
  double walk = 0;
  char buf[64];
  for (int i = 0; i < 600; ++i) {
    const double xi = 0.00085 * i;
    walk += g(rng);
    std::snprintf(buf, sizeof buf, "%.17g", xi);
    csv << buf << ",";
    x.push_back(xi);
    if (i % 37 == 5) {
      csv << "\n";  // empty field: missing
      z.push_back(std::nan(""));
    } else if (i % 53 == 7) {
      csv << "NaN\n";
      z.push_back(std::nan(""));
    } else {
      std::snprintf(buf, sizeof buf, "%.17g", walk);
      csv << buf << "\n";
      z.push_back(walk);
    }
  }
  const std::string path = Write("walk.csv", csv.str());
  std::string out, err;
  ASSERT_EQ(Run({path, "--scales-m", "0.01,0.05,0.2"}, out, err), 0) << err;
  const auto doc = nlohmann::json::parse(out);
  const std::vector<double> scales{0.01, 0.05, 0.2};
  core::MultiscaleResult ref;
  core::MultiscaleVarianceReference(x, z, scales, core::Detrend::kLeastSquares, ref);
  ASSERT_EQ(doc["scales_m"].size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_DOUBLE_EQ(doc["scales_m"][k].get<double>(), scales[k]);
    const double v = doc["variance_m2"][k].get<double>();
    EXPECT_NEAR(v, ref.variance_m2[k], 1e-9 * ref.variance_m2[k]);
    EXPECT_NEAR(doc["std_m"][k].get<double>(), std::sqrt(ref.variance_m2[k]),
                1e-9 * std::sqrt(ref.variance_m2[k]));
    EXPECT_EQ(doc["windows"][k].get<int>(), ref.windows[k]);
  }
  EXPECT_EQ(doc["samples"].get<int>(), 600);
  EXPECT_EQ(doc["detrend"].get<std::string>(), "ls");
}

TEST_F(AnalyzeTest, ParsesEveryNumberToTheDoubleStrtodGives) {
  // The reader's fast path (short decimals) and its from_chars fallback must both give the
  // correctly rounded double: printed in many formats, each value reads back as strtod
  // reads the same text.
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> e(-30, 30);
  const char* formats[] = {"%.17g", "%.6f", "%.9e", "%g", "%.3f", "%.15g", "%.2e", "%.0f"};
  std::ostringstream csv;
  csv << "x_m,z_m\n";
  std::vector<std::string> texts;
  char buf[64];
  for (int i = 0; i < 4000; ++i) {
    std::snprintf(buf, sizeof buf, formats[i % 8], u(rng) * std::pow(10.0, e(rng)));
    texts.emplace_back(buf);
    csv << i << "," << buf << "\n";
  }
  csv << "4000,  +0.5 \n4001,-.25\n4002,7.\n4003,1E+2\n4004,12345678901234567890\n";
  for (const char* t : {"0.5", "-.25", "7.", "1E+2", "12345678901234567890"}) texts.emplace_back(t);
  const std::string path = Write("numbers.csv", csv.str());
  const ProfileCsv p = ReadProfileCsv(path);
  ASSERT_EQ(p.z_m.size(), texts.size());
  for (std::size_t i = 0; i < texts.size(); ++i) {
    EXPECT_EQ(p.z_m[i], std::strtod(texts[i].c_str(), nullptr)) << texts[i];
    EXPECT_EQ(p.x_m[i], static_cast<double>(i));
  }
}

TEST_F(AnalyzeTest, EverySpellingInALongFileReadsAsStrtodReadsIt) {
  // In a long file the common fields go through the in-place fast path (digit runs,
  // Clinger's rule) and the rest through from_chars: both must give strtod's double for
  // every spelling, in any column, with CRLF and LF, blank lines and comments between the
  // rows (a comment before the header too), whatever the length of the line.
  const std::vector<std::string> spellings{
      "0",        "-0",        "-0.0",     "1.",       ".5",        "-.5",
      "1e5",      "1E-05",     "-6.374073417e-05",     "1e+022",    "1e23",
      "2.5e-22",  "2.5e-23",   "9007199254740992",     "9007199254740993",
      "123456789012345678901", "0.0000000000000000000001",   "1234567890123456.5",
      "12345678.12345678",     "-1.7976931348623157e308",    "1e-0005",
      "+1.5",     " 1.5",      "1.5 ",     "\t-2\t",   "007.250",   "0.1000000000000000055511151231257827"};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> e(-25, 25);
  const char* formats[] = {"%.17g", "%.6f", "%.9e", "%g", "%.3E", "%.15g", "%.2e", "%.0f"};
  std::vector<std::string> texts;
  char buf[64];
  for (int i = 0; i < 3000; ++i) {
    if (i % 5 == 0) {
      texts.push_back(spellings[(i / 5) % spellings.size()]);
    } else {
      std::snprintf(buf, sizeof buf, formats[i % 8], u(rng) * std::pow(10.0, e(rng)));
      texts.emplace_back(buf);
    }
  }
  const auto value_of = [](const std::string& t) { return std::strtod(t.c_str(), nullptr); };
  for (const bool crlf : {false, true}) {
    // Columns: an id, z (a spelling), a long text column, x (i in metres, spelt as %.6f).
    std::ostringstream csv;
    const std::string nl = crlf ? "\r\n" : "\n";
    csv << "# a comment before the header, with, commas" << nl << nl << "id,z_m,note,x_m" << nl;
    for (std::size_t i = 0; i < texts.size(); ++i) {
      std::snprintf(buf, sizeof buf, "%.6f", 0.001 * static_cast<double>(i));
      csv << "r" << i << "," << texts[i] << "," << std::string(i % 97, 'n') << "," << buf << nl;
      if (i % 101 == 50) csv << nl;                          // a blank line
      if (i % 211 == 7) csv << "  # 1,2,3,4" << nl;          // a comment among the rows
      if (i % 307 == 9) csv << " \t " << nl;                 // blanks only
    }
    const ProfileCsv p = ReadProfileCsv(Write(crlf ? "crlf.csv" : "lf.csv", csv.str()));
    ASSERT_EQ(p.z_m.size(), texts.size());
    for (std::size_t i = 0; i < texts.size(); ++i) {
      EXPECT_EQ(p.z_m[i], value_of(texts[i])) << "'" << texts[i] << "' crlf " << crlf;
      std::snprintf(buf, sizeof buf, "%.6f", 0.001 * static_cast<double>(i));
      EXPECT_EQ(p.x_m[i], value_of(buf)) << buf;
    }
  }
}

TEST_F(AnalyzeTest, RowsOfOneShapeReadAsStrtodReadsThem) {
  // Rows whose bytes differ only in their digits (one shape) are parsed by the plan of the
  // first of them: every value must still be strtod's double, bit for bit, where the digits
  // leave Clinger's bounds (a mantissa over 2^53, a power of ten beyond 22), where the shape
  // changes back and forth (a sign, an exponent's sign), in any column order, with CRLF; x
  // (increasing) in a few formats. Where the processor has AVX2, runs of one shape go through
  // ParsePlannedRunAvx2, the rest through the plan one row at a time.
  // Templates: 'D' a random digit, anything else as written.
  const std::vector<std::string> templates{
      "D.DDDDDD",         "-D.DDDDDDDDDe-DD", "D.DDDDDDDDDe+DD",  "DDDDDDDDDDDDDDDD",
      "D.DDDDDDDDDDDDDDDDDD", "DDDDDDDDDDDDDDDD.D", "D.DE-DD", "DE+0DD", "DE-2DD", ".DDD", "DDD.",
      "-0.D", "0.00000000000000000000D", "DDDDDDD.DDDDDDDDD", "D", "-DDDDe-D"};
  std::mt19937_64 rng(20261225);
  std::uniform_int_distribution<int> digit(0, 9), coin(0, 3);
  const auto spell = [&](const std::string& t) {
    std::string s = t;
    for (char& c : s)
      if (c == 'D') c = static_cast<char>('0' + digit(rng));
    // Now and then the sign or the exponent's sign flips: another shape within the run.
    if (coin(rng) == 0 && s[0] != '-') s = "-" + s;
    const auto e = s.find_first_of("eE");
    if (e != std::string::npos && e + 1 < s.size() && coin(rng) == 0)
      s[e + 1] = s[e + 1] == '-' ? '+' : '-';
    return s;
  };
  const auto bits = [](double v) {
    std::uint64_t b;
    std::memcpy(&b, &v, sizeof b);
    return b;
  };
  for (const char* header : {"x_m,z_m", "z_m,x_m", "id,x_m,note,z_m"}) {
    for (const bool crlf : {false, true}) {
      const std::string nl = crlf ? "\r\n" : "\n";
      std::string csv = std::string(header) + nl;
      std::vector<std::string> x_text, z_text;
      for (std::size_t t = 0; t < templates.size(); ++t)
        for (int i = 0; i < 300; ++i) {
          // x increasing (the reader checks its order), spelt one way per run.
          const char* x_formats[] = {"%.6f", "%.9e", "%.17g", "%.4f", "%.3E", "%.12f"};
          char buf[64];
          std::snprintf(buf, sizeof buf, x_formats[t % 6], 0.001 * static_cast<double>(x_text.size()));
          x_text.emplace_back(buf);
          z_text.push_back(spell(templates[t]));
          const std::string& x = x_text.back();
          const std::string& z = z_text.back();
          if (header[0] == 'x') csv += x + "," + z + nl;
          else if (header[0] == 'z') csv += z + "," + x + nl;
          else csv += std::to_string(i) + "," + x + ",n," + z + nl;
        }
      const std::string name = std::string(header[0] == 'i' ? "four" : header) + (crlf ? "_crlf" : "");
      for (const ProfileCsv& p : {ReadProfileCsv(Write("shape.csv", csv)), ParseProfileCsv(csv, name)}) {
        ASSERT_EQ(p.z_m.size(), z_text.size()) << name;
        std::size_t wrong = 0;
        for (std::size_t i = 0; i < z_text.size(); ++i) {
          const bool x_ok = bits(p.x_m[i]) == bits(std::strtod(x_text[i].c_str(), nullptr));
          const bool z_ok = bits(p.z_m[i]) == bits(std::strtod(z_text[i].c_str(), nullptr));
          if ((!x_ok || !z_ok) && wrong++ < 5)
            ADD_FAILURE() << name << " row " << i << ": '" << x_text[i] << "' -> " << p.x_m[i]
                          << ", '" << z_text[i] << "' -> " << p.z_m[i];
        }
        EXPECT_EQ(wrong, 0u) << name;
      }
    }
  }
}

TEST_F(AnalyzeTest, AMalformedNumberInALongFileNamesItsLine) {
  // Each malformed spelling, on line 1502 of a long file (where the fast path meets it
  // first and leaves it to the general one), is one line naming file:line, the column and
  // the text.
  std::ostringstream head, tail;
  head << "x_m,z_m\n";
  for (int i = 0; i < 1500; ++i) head << 0.001 * i << "," << -1.25e-4 * (i % 7) << "\n";
  for (int i = 1501; i < 3000; ++i) tail << 0.001 * i << "," << 2.5e-4 << "\n";
  const std::string p = (dir_ / "bad.csv").string();
  for (const std::string bad :
       {"1e", "1e+", "--1", "1.2.3", "1e5.3", "1,5e-3x", "0x1p3", "1e999", "inf", "e5", ".", "-", "1 2"}) {
    const std::string text = head.str() + "1.5," + bad + "\n" + tail.str();
    const std::string expected = bad == "1,5e-3x"
                                     ? p + ":1502: expected 2 fields like the header, got 3"
                                     : p + ":1502: z_m is not a number: '" + bad + "'";
    EXPECT_EQ(ErrorOf(text, "bad.csv"), expected) << bad;
  }
  // The same in the x column, and a row with a field too few.
  EXPECT_EQ(ErrorOf(head.str() + "1.5e-x,0\n" + tail.str(), "bad.csv"),
            p + ":1502: x_m is not a number: '1.5e-x'");
  EXPECT_EQ(ErrorOf(head.str() + "1.5\n" + tail.str(), "bad.csv"),
            p + ":1502: expected 2 fields like the header, got 1");
}

TEST_F(AnalyzeTest, LongFileIsTheFileInOrder) {
  // A file of many blocks (5.5 MB): the samples are every row in order (blank lines skipped
  // near both ends), and a bad field late in the file names its own line.
  std::ostringstream csv;
  csv << "x_m,z_m\n";
  const int rows = 260000;  // about 5.5 MB
  for (int i = 0; i < rows; ++i) {
    csv << i << ",0.000" << (i % 1000) << "123456789\n";
    if (i == 10 || i == rows - 10) csv << "\n";
  }
  const std::string text = csv.str();
  ASSERT_GT(text.size(), 5u << 20);
  const ProfileCsv p = ReadProfileCsv(Write("long.csv", text));
  ASSERT_EQ(p.x_m.size(), static_cast<std::size_t>(rows));
  for (int i = 0; i < rows; i += 997) {
    EXPECT_EQ(p.x_m[i], i);
    EXPECT_EQ(p.z_m[i],
              std::strtod(("0.000" + std::to_string(i % 1000) + "123456789").c_str(), nullptr));
  }
  // Row 200000 is on line 200000 + 2 (header) + 1 (blank line after row 10).
  std::string bad = text;
  const std::string row = "\n200000,0.000";
  bad.replace(bad.find(row) + 1, 6, "2e0e00");
  EXPECT_EQ(ErrorOf(bad, "bad.csv"),
            (dir_ / "bad.csv").string() + ":200003: x_m is not a number: '2e0e00'");
}

TEST_F(AnalyzeTest, AFileReadInBlocksIsItsTextParsedInMemory) {
  // A regular file is read in 256 KiB blocks; the samples and the error lines must be those of
  // the same text parsed in memory (ParseProfileCsv): a line longer than a block, 3 MB of blank
  // lines first (far fewer rows than the columns have room for), a header after more than a
  // block of comments, CRLF, a last line without its newline.
  const auto rows = [](int count, int from, const std::string& nl) {
    std::string text;
    char buf[64];
    for (int i = from; i < from + count; ++i) {
      std::snprintf(buf, sizeof buf, "%.6f,%.9e", 0.001 * i, 1e-4 * std::sin(0.37 * i));
      text += buf + nl;
    }
    return text;
  };
  std::string wide = "x_m,note,z_m\n";
  for (int i = 0; i < 5000; ++i)
    wide += std::to_string(0.001 * i) + "," + std::string(i == 2500 ? 300000 : 3, 'n') + "," +
            std::to_string(0.25 * (i % 7)) + "\n";
  const std::vector<std::pair<std::string, std::string>> files{
      {"wide.csv", wide},
      {"blank_half.csv", "x_m,z_m\n" + std::string(3 << 20, '\n') + rows(100000, 0, "\n")},
      {"late_header.csv", std::string(300000, '#') + "\nx_m,z_m\n" + rows(2000, 0, "\n")},
      {"crlf.csv", "x_m,z_m\r\n" + rows(250000, 0, "\r\n")},
      {"no_newline.csv", "x_m,z_m\n" + rows(3000, 0, "\n") + "3.1,0.5"}};
  for (const auto& [name, text] : files) {
    const ProfileCsv read = ReadProfileCsv(Write(name, text));
    const ProfileCsv parsed = ParseProfileCsv(text, name);
    ASSERT_EQ(read.x_m.size(), parsed.x_m.size()) << name;
    EXPECT_GE(read.x_m.size(), 2000u) << name;
    bool same = true;
    for (std::size_t i = 0; i < read.x_m.size(); ++i)
      same = same && std::memcmp(&read.x_m[i], &parsed.x_m[i], sizeof(double)) == 0 &&
             std::memcmp(&read.z_m[i], &parsed.z_m[i], sizeof(double)) == 0;
    EXPECT_TRUE(same) << name;
  }
  // A fault after 3 MB of blank lines, and an order fault (its line found by reading the file
  // again): the same lines as from the text.
  const std::string head = "x_m,z_m\n" + std::string(3 << 20, '\n') + rows(100000, 0, "\n");
  std::string bad_number = head, out_of_order = head;
  bad_number.replace(bad_number.find("\n0.099000,") + 1, 8, "0.09g000");  // row 99
  out_of_order.replace(out_of_order.find("\n0.099000,") + 1, 8, "0.012000");
  for (const std::string& text : {bad_number, out_of_order}) {
    const std::string path = Write("fault.csv", text);
    std::string from_text;
    try {
      ParseProfileCsv(text, path);
    } catch (const InputError& e) {
      from_text = e.what();
    }
    EXPECT_NE(from_text.find(path + ":" + std::to_string((3 << 20) + 2 + 99)), std::string::npos)
        << from_text;
    EXPECT_EQ(ErrorOf(text, "fault.csv"), from_text);
  }
}

TEST_F(AnalyzeTest, StraightLineWithOtherColumnsAndRobustDetrend) {
  std::ostringstream csv;
  csv << "row,z_m,x_m\r\n";  // any column order, CRLF line ends
  for (int i = 0; i < 300; ++i)
    csv << i << "," << 0.01 + 0.002 * i * 0.001 << "," << 0.001 * i << "\r\n";
  const std::string path = Write("line.csv", csv.str());
  for (const char* d : {"ls", "huber", "tukey", "theil-sen"}) {
    std::string out, err;
    ASSERT_EQ(Run({path, "--detrend", d}, out, err), 0) << err;
    const auto doc = nlohmann::json::parse(out);
    EXPECT_EQ(doc["detrend"].get<std::string>(), d);
    EXPECT_EQ(doc["scales_m"].size(), 8u);  // the processing default
    for (const auto& s : doc["std_m"]) EXPECT_LT(s.get<double>(), 1e-9) << d;
  }
}

TEST_F(AnalyzeTest, ScalesThatDoNotFitAreNull) {
  const std::string path = Write("short.csv", "x_m,z_m\n0,0\n0.001,0.001\n0.002,-0.001\n0.003,0\n");
  std::string out, err;
  ASSERT_EQ(Run({path, "--scales-m", "0.003,1"}, out, err), 0) << err;
  const auto doc = nlohmann::json::parse(out);
  EXPECT_TRUE(doc["std_m"][0].is_number());
  EXPECT_TRUE(doc["std_m"][1].is_null());
  EXPECT_EQ(doc["windows"][1].get<int>(), 0);
}

TEST_F(AnalyzeTest, BadCsvIsOneLineNamingFileAndLine) {
  const std::string missing = (dir_ / "nope.csv").string();
  std::string out, err;
  EXPECT_EQ(Run({missing}, out, err), 2);
  EXPECT_EQ(err, missing + ": cannot open profile file");

  const std::string p = (dir_ / "p.csv").string();
  EXPECT_EQ(ErrorOf(""), p + ": empty file, expected a header line 'x_m,z_m'");
  EXPECT_EQ(ErrorOf("x_m,z_m\n"),
            p + ": 0 samples after the header, need at least 3 rows of x_m,z_m");
  // A header that ends the file without a newline (a fuzzer find: the reader stepped past
  // the end of the text).
  EXPECT_EQ(ErrorOf("x_m,z_m"),
            p + ": 0 samples after the header, need at least 3 rows of x_m,z_m");
  EXPECT_EQ(ErrorOf("x_m,z_m\r0e-300m,z_m"),
            p + ": 0 samples after the header, need at least 3 rows of x_m,z_m");
  EXPECT_EQ(ErrorOf("0.1,0.2\n0.2,0.3\n"),
            p + ":1: expected a header naming columns x_m,z_m, got '0.1,0.2'");
  EXPECT_EQ(ErrorOf("x_m,z_m\n0,0\n0.001,abc\n0.002,0\n"), p + ":3: z_m is not a number: 'abc'");
  EXPECT_EQ(ErrorOf("x_m,z_m\n0,0\n0.001,0\n\n0.002e,0\n"),
            p + ":5: x_m is not a number: '0.002e'");
  EXPECT_EQ(ErrorOf("x_m,z_m\n0,0\n0.001\n"), p + ":3: expected 2 fields like the header, got 1");
  for (const std::string& e : {ErrorOf(""), ErrorOf("x_m,z_m\n0,1e999\n")})
    EXPECT_EQ(e.find('\n'), std::string::npos);
  EXPECT_EQ(ErrorOf("x_m,z_m\n0,1e999\n"), p + ":2: z_m is not a number: '1e999'");
}

TEST_F(AnalyzeTest, BadOptionsExitTwo) {
  const std::string path = Write("ok.csv", "x_m,z_m\n0,0\n0.001,0.001\n0.002,0\n0.003,0.002\n");
  std::string out, err;
  EXPECT_EQ(Run({path, "--scales-m", "0.01,-2"}, out, err), 2);
  EXPECT_EQ(err, "--scales-m: each scale must be a number > 0 (metres), got '-2'");
  EXPECT_EQ(Run({path, "--scales-m", "0.02,0.01"}, out, err), 2);
  EXPECT_EQ(err, "--scales-m: scales must be strictly increasing, got '0.02,0.01'");
  EXPECT_EQ(Run({path, "--detrend", "median"}, out, err), 2);
  EXPECT_NE(err.find("median"), std::string::npos);
}

TEST_F(AnalyzeTest, BadProfilesNameTheFileAndLine) {
  const std::string p = (dir_ / "p.csv").string();
  // x duplicated, or out of order, is refused with the line that breaks the order.
  EXPECT_EQ(ErrorOf("x_m,z_m\n0,0\n0.001,0\n0.001,1\n0.002,0\n"),
            p + ":4: x_m 0.001 repeats line 3; x must be strictly monotonic");
  EXPECT_EQ(ErrorOf("x_m,z_m\n0,0\n0.002,0\n0.001,1\n0.003,0\n"),
            p + ":4: x_m 0.001 decreases after 0.002 (line 3); x must be strictly monotonic");
  // Missing x (empty) is a missing sample, not a break in the order; decreasing x is fine.
  EXPECT_EQ(ErrorOf("x_m,z_m\n0.003,0\n,1\n0.002,0\n0.001,0\n"), "no error");
  EXPECT_EQ(ErrorOf("x_m,z_m\n0,nan\n0.001,\n0.002,NaN\n"),
            p + ": no finite z_m among 3 samples (all empty or nan)");
  // A leading '+' and blanks around numbers are accepted as before.
  EXPECT_EQ(ErrorOf("x_m , z_m\n +0 , 1 \n0.001,+2\n0.002,-1e-3\r\n"), "no error");
}

TEST_F(AnalyzeTest, ScalesThatCannotBeComputedExitTwo) {
  const std::string path =
      Write("coarse.csv", "x_m,z_m\n0,0\n0.005,1\n0.010,0\n0.015,1\n0.020,0\n");
  std::string out, err;
  // 10 mm at 5 mm spacing is 2 samples: no detrended variance (docs/design.md §5).
  EXPECT_EQ(Run({path, "--scales-m", "0.01,0.02"}, out, err), 2);
  EXPECT_EQ(err, path +
                     ": scale 0.01 m is 2 sample(s) at the profile's spacing 0.005 m; each "
                     "scale needs >= 3 samples (--scales-m)");
  EXPECT_EQ(out, "");
  // The smallest window longer than the profile.
  EXPECT_EQ(Run({path, "--scales-m", "0.05,0.1"}, out, err), 2);
  EXPECT_EQ(err, path +
                     ": 5 samples are fewer than the smallest window (0.05 m at spacing "
                     "0.005 m)");
}

TEST_F(AnalyzeTest, SeveralProfilesAsJsonArrayAndCsv) {
  // A straight line (variance 0) and a zig-zag: in a several-file call each profile's
  // result is exactly what a call with that file alone gives.
  const std::string a = Write("a.csv", "x_m,z_m\n0,0\n0.001,0.002\n0.002,0.004\n0.003,0.006\n");
  const std::string b =
      Write("b.csv", "x_m,z_m\n0,0.001\n0.001,-0.001\n0.002,0.001\n0.003,-0.001\n0.004,0.001\n");
  std::string out, err, single;
  ASSERT_EQ(Run({b, "--scales-m", "0.003"}, single, err), 0) << err;
  ASSERT_EQ(Run({a, b, "--scales-m", "0.003"}, out, err), 0) << err;
  const auto docs = nlohmann::json::parse(out);
  ASSERT_TRUE(docs.is_array());
  ASSERT_EQ(docs.size(), 2u);
  EXPECT_EQ(docs[0]["profile"].get<std::string>(), a);
  EXPECT_LT(docs[0]["std_m"][0].get<double>(), 1e-12);
  EXPECT_EQ(docs[1], nlohmann::json::parse(single));

  ASSERT_EQ(Run({a, b, "--scales-m", "0.003", "--format", "csv"}, out, err), 0) << err;
  std::istringstream lines(out);
  std::string header, row_a, row_b, extra;
  std::getline(lines, header);
  std::getline(lines, row_a);
  std::getline(lines, row_b);
  EXPECT_FALSE(std::getline(lines, extra));
  EXPECT_EQ(header,
            "profile,detrend,scale_m,variance_m2,std_m,windows,window_samples,noise_floor_std_m,"
            "corrected_std_m,std_ci_low_m,std_ci_high_m,corrected_ci_low_m,corrected_ci_high_m,"
            "corrected_upper_bound");
  const double var_b = docs[1]["variance_m2"][0].get<double>();
  char expected[256];
  std::snprintf(expected, sizeof expected, "%s,ls,0.003,", b.c_str());
  EXPECT_EQ(row_b.rfind(expected, 0), 0u) << row_b;
  // The CSV's variance is the JSON's to the last bit (shortest round-trip text).
  const std::string after = row_b.substr(std::strlen(expected));
  EXPECT_EQ(std::stod(after.substr(0, after.find(','))), var_b);
  // 4 samples, windows of 3: 2 window starts of 3 samples each. A straight line has no
  // noise (floor 0) and no signal: corrected 0, an upper bound; too short for an interval.
  EXPECT_EQ(row_a.substr(row_a.find(",2,3,")), ",2,3,0,0,,,0,0,1") << row_a;
  EXPECT_TRUE(docs[0]["corrected_upper_bound"][0].get<bool>());
  EXPECT_EQ(docs[0]["height_noise_std_m"].get<double>(), 0.0);
}

TEST_F(AnalyzeTest, DashReadsStandardInput) {
  const std::string path = Write("in.csv", "x_m,z_m\n0,0\n0.001,0.001\n0.002,-0.001\n0.003,0\n");
  std::string from_file, err;
  ASSERT_EQ(Run({path, "--scales-m", "0.003"}, from_file, err), 0) << err;
  // Standard input redirected to the same file.
  const int saved = dup(fileno(stdin));
  ASSERT_NE(std::freopen(path.c_str(), "r", stdin), nullptr);
  std::string from_stdin;
  const int code = Run({"-", "--scales-m", "0.003"}, from_stdin, err);
  dup2(saved, fileno(stdin));
  close(saved);
  clearerr(stdin);
  ASSERT_EQ(code, 0) << err;
  auto a = nlohmann::json::parse(from_file), b = nlohmann::json::parse(from_stdin);
  EXPECT_EQ(b["profile"].get<std::string>(), "-");
  a.erase("profile");
  b.erase("profile");
  EXPECT_EQ(a, b);
  // Standard input is read from where it stands (`{ read -r line; roughscan analyze -; }`):
  // a file whose first line was consumed before gives the same profile.
  const std::string later =
      Write("later.csv", "not,a,header\nx_m,z_m\n0,0\n0.001,0.001\n0.002,-0.001\n0.003,0\n");
  const int saved_again = dup(fileno(stdin));
  ASSERT_NE(std::freopen(later.c_str(), "r", stdin), nullptr);
  ASSERT_EQ(lseek(fileno(stdin), 13, SEEK_SET), 13);  // past "not,a,header\n"
  std::string from_later;
  const int later_code = Run({"-", "--scales-m", "0.003"}, from_later, err);
  dup2(saved_again, fileno(stdin));
  close(saved_again);
  clearerr(stdin);
  ASSERT_EQ(later_code, 0) << err;
  auto c = nlohmann::json::parse(from_later);
  c.erase("profile");
  EXPECT_EQ(a, c);
}

TEST(AnalyzeProfileParametersTest, ReportsTheProfileParametersAndTheScalingExponent) {
  // A cosine of amplitude 2 mm, 20 mm wavelength, 25 periods at 0.1 mm (issue 20): Rq = A /
  // sqrt 2, Ra = 2 A / pi (core/measure/profile_parameters.hpp); a scaling exponent per profile.
  std::vector<double> x(5000), z(5000);
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] = 1e-4 * static_cast<double>(i), z[i] = 0.002 * std::cos(2.0 * M_PI * x[i] / 0.02);
  core::MultiscaleVariance kernel({0.002, 0.004}, core::Detrend::kLeastSquares);
  // On request only (--parameters): without it the object has neither section.
  EXPECT_FALSE(AnalyzeProfile("cos", x, z, kernel, core::Detrend::kLeastSquares)
                   .contains("profile_parameters"));
  const nlohmann::json doc =
      AnalyzeProfile("cos", x, z, kernel, core::Detrend::kLeastSquares, /*parameters=*/true);
  EXPECT_NEAR(doc["profile_parameters"]["rq_m"].get<double>(), 0.002 / std::sqrt(2.0), 1e-5);
  EXPECT_NEAR(doc["profile_parameters"]["ra_m"].get<double>(), 0.004 / M_PI, 1e-5);
  EXPECT_NEAR(doc["profile_parameters"]["rku"].get<double>(), 1.5, 1e-2);
  // One profile: its interval from its ten blocks (core::FitProfileScalingExponent), around
  // the whole profile's slope.
  const nlohmann::json& e = doc["scaling_exponent"];
  ASSERT_TRUE(e["slope"].is_number());
  EXPECT_EQ(e["blocks"].get<int>(), core::kProfileBlocks);
  ASSERT_TRUE(e["ci95"][0].is_number() && e["ci95"][1].is_number());
  EXPECT_LE(e["ci95"][0].get<double>(), e["slope"].get<double>());
  EXPECT_GE(e["ci95"][1].get<double>(), e["slope"].get<double>());
  // A profile shorter than two windows of the widest scale per block: no interval.
  std::vector<double> xs(x.begin(), x.begin() + 300), zs(z.begin(), z.begin() + 300);
  const nlohmann::json short_doc =
      AnalyzeProfile("short", xs, zs, kernel, core::Detrend::kLeastSquares, /*parameters=*/true);
  EXPECT_TRUE(short_doc["scaling_exponent"]["ci95"][0].is_null());
  EXPECT_EQ(short_doc["scaling_exponent"]["blocks"].get<int>(), 0);
}

}  // namespace
}  // namespace roughscan::app
