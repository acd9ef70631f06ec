#include "app/stripe_visibility.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

namespace roughscan::app {
namespace {

// A laser at full power found on 10 % of the rows in full sun behind the filter.
StripeVisibilityInput WeakLaserInSun() {
  StripeVisibilityInput in;
  in.rows_searched = 1000;
  in.rows_found = 100;
  in.stripe_contrast = 2.5;
  in.laser_power_mw = 5.0;
  in.configured_power_mw = 5.0;
  in.sun_w_m2 = 1000.0;
  in.bandpass_nm = 10.0;
  return in;
}

TEST(StripeVisibilityTest, WarnsOnceWithTheNumbersWhenTheFullLaserIsNotSeen) {
  const StripeVisibility v = DiagnoseStripeVisibility(WeakLaserInSun());
  EXPECT_DOUBLE_EQ(v.rows_found_fraction, 0.1);
  EXPECT_EQ(v.warning,
            "stripe not visible: found on 10 % of rows, stripe contrast 2.5 (a row needs 6), "
            "laser 5 mW at full power, sun 1000 W/m2, 10 nm filter; the laser-power study "
            "(docs/studies.md) gives 24 mW at 1000 W/m2");
}

TEST(StripeVisibilityTest, ScalesTheStudysPowerToAWeakerSun) {
  StripeVisibilityInput in = WeakLaserInSun();
  in.sun_w_m2 = 500.0;
  in.bandpass_nm = 0.0;
  const std::string w = DiagnoseStripeVisibility(in).warning;
  EXPECT_NE(w.find("sun 500 W/m2, no filter"), std::string::npos) << w;
  EXPECT_NE(w.find("gives 50 mW at 1000 W/m2 (~25 mW scaled to this sun)"), std::string::npos) << w;
}

TEST(StripeVisibilityTest, NoWarningWhenSeenOrWhenTheLoopHadDimmedTheLaser) {
  StripeVisibilityInput in = WeakLaserInSun();
  in.rows_found = 600;  // seen on 60 % of rows
  EXPECT_TRUE(DiagnoseStripeVisibility(in).warning.empty());
  in = WeakLaserInSun();
  in.laser_power_mw = 2.0;  // dimmed: more power was there
  EXPECT_TRUE(DiagnoseStripeVisibility(in).warning.empty());
  in.rows_searched = 0;  // nothing searched: no diagnosis
  EXPECT_TRUE(std::isnan(DiagnoseStripeVisibility(in).rows_found_fraction));
}

TEST(StripeVisibilityTest, ReportFieldHoldsTheWarningOrNull) {
  nlohmann::ordered_json report;
  AddStripeVisibility(WeakLaserInSun(), report, nullptr);
  EXPECT_DOUBLE_EQ(report["exposure"]["stripe_contrast"].get<double>(), 2.5);
  EXPECT_DOUBLE_EQ(report["exposure"]["laser_power_mw"].get<double>(), 5.0);
  EXPECT_EQ(report["exposure"]["warning"].get<std::string>().rfind("stripe not visible", 0), 0u);
  StripeVisibilityInput seen = WeakLaserInSun();
  seen.rows_found = 990;
  AddStripeVisibility(seen, report, nullptr);
  EXPECT_TRUE(report["exposure"]["warning"].is_null());
}

}  // namespace
}  // namespace roughscan::app
