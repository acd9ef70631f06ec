// libFuzzer target: the analyze verb's profile CSV reader and the JSON it prints
// (app/verb_analyze.hpp). The input is written to a file (the reader takes a path) and run
// through RunAnalyze with least-squares detrending and the default scales. Bad input must
// end in app::InputError; a successful run must print one JSON document whose numbers are
// finite (a missing value is null) and whose lists have one entry per scale.
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "app/verb_analyze.hpp"
#include "app/verbs.hpp"
#include "fuzz/fuzz_support.hpp"

namespace {

using roughscan::fuzz::Fail;

// Every number in the document must be finite; recurses through arrays and objects.
void CheckFinite(const nlohmann::json& j, const std::string& where) {
  if (j.is_number_float() && !std::isfinite(j.get<double>())) Fail(where + " is not finite");
  if (j.is_array() || j.is_object())
    for (auto it = j.begin(); it != j.end(); ++it)
      CheckFinite(*it, where + "/" + (j.is_object() ? it.key() : std::string("[]")));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const roughscan::fuzz::ScratchDir dir;
  roughscan::app::AnalyzeOptions options;
  const std::string path = dir.Write("profile.csv", roughscan::fuzz::AsText(data, size)).string();
  options.profile_paths = {path};
  std::ostringstream out;
  try {
    const int code = roughscan::app::RunAnalyze(options, out);
    if (code != 0) Fail("RunAnalyze returned " + std::to_string(code) + " without throwing");
  } catch (const roughscan::app::InputError& e) {
    if (std::string(e.what()).find(path) == std::string::npos)
      Fail(std::string("error does not name the file: ") + e.what());
    return 0;
  }
  const nlohmann::json doc = nlohmann::json::parse(out.str(), nullptr, false);
  if (doc.is_discarded()) Fail("analyze printed something that is not JSON");
  CheckFinite(doc, "");
  const std::size_t scales = doc.at("scales_m").size();
  for (const char* key : {"variance_m2", "std_m", "windows"})
    if (doc.at(key).size() != scales) Fail(std::string(key) + " has the wrong length");
  return 0;
}
