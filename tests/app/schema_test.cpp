// The generated schema documents every key, and docs/scenarios.md is exactly that text.
#include "app/schema.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace roughscan::app {
namespace {

TEST(SchemaTest, DocumentsKeysWithUnitDefaultAndRange) {
  const std::string md = ScenarioSchemaMarkdown();
  EXPECT_NE(md.find("| `sensor.camera.focal_px` | number | px | `450` | > 0, <= 100000 |"),
            std::string::npos);
  EXPECT_NE(md.find("| `processing.detrend` | string |  | `ls` | one of `ls`, `huber`, "
                    "`tukey`, `theil-sen` |"),
            std::string::npos);
  EXPECT_NE(md.find("| `backend` | string |  | `sim` | one of `sim`, `hw`, `replay:...` |"),
            std::string::npos);
  EXPECT_NE(md.find("| `sensor.calibration` | path |  | (empty) | relative to the scenario "
                    "file; must exist when set |"),
            std::string::npos);
  EXPECT_NE(md.find("## `terrain.regions.N`"), std::string::npos);
  EXPECT_NE(md.find("| `terrain.regions.N.surface` |"), std::string::npos);
  for (const char* key :
       {"`name`", "`seed`", "`frames`", "`terrain.base.type`", "`terrain.size_m`",
        "`lighting.sun.irradiance_w_m2`", "`platform.jitter.roll_std_deg`", "`processing.scales_m`",
        "`processing.running_average_frames`", "`sensor.laser.stripes`"})
    EXPECT_NE(md.find(std::string("| ") + key + " |"), std::string::npos) << key;
}

TEST(SchemaTest, DocsScenariosMdIsTheGeneratedText) {
  const std::filesystem::path doc =
      std::filesystem::path(ROUGHSCAN_SOURCE_DIR) / "docs" / "scenarios.md";
  std::ifstream in(doc);
  ASSERT_TRUE(in) << doc;
  std::ostringstream text;
  text << in.rdbuf();
  EXPECT_TRUE(text.str() == ScenarioSchemaMarkdown())
      << doc << " is out of date; regenerate it with: build/app/roughscan schema > "
      << "docs/scenarios.md";
}

}  // namespace
}  // namespace roughscan::app
