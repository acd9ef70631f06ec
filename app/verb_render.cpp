// `roughscan render SCENARIO.yaml --out DIR [--frames N] [--seed N] [--set KEY=VALUE]...`
// (docs/design.md §7): runs the simulator alone and writes, per frame, the 8-bit image
// (frame_NNNNNN.png), the depth along the optical axis in metres (depth_NNNNNN.exr,
// +inf where the ray misses the terrain), the surface class per pixel (labels_NNNNNN.png,
// core::SurfaceClass values) and the stripe truth per row (stripe_NNNNNN.csv), plus
// poses.json with every frame's poses, exposure and truth scalars. Files go through
// OpenImageIO.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "app/backend.hpp"
#include "app/scenario_loader.hpp"
#include "app/verbs.hpp"
#include "core/base/surface_class.hpp"
#include "hw/image_io.hpp"
#include "sim/simulator.hpp"

namespace roughscan::app {

namespace {

struct RenderArgs {
  std::string scenario, out, frames, seed;
  std::vector<std::string> sets;
};

std::string Numbered(const char* stem, std::int64_t index, const char* ext) {
  char name[64];
  std::snprintf(name, sizeof name, "%s_%06lld.%s", stem, static_cast<long long>(index), ext);
  return name;
}

nlohmann::json Matrix(const Eigen::Isometry3d& x) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 4; ++c) row.push_back(x.matrix()(r, c));
    rows.push_back(row);
  }
  return rows;
}

// A number or null (JSON has no NaN).
nlohmann::json Finite(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

int RunRender(const RenderArgs& args) {
  const Scenario scenario =
      LoadScenario(args.scenario, CommandLineOverrides(args.sets, args.seed, args.frames));

  const std::filesystem::path out_dir(args.out);
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec || !std::filesystem::is_directory(out_dir))
    throw InputError("--out " + out_dir.string() + ": cannot create the output folder" +
                     (ec ? " (" + ec.message() + ")" : std::string()));

  const core::Calibration calibration = CalibrationFor(scenario);
  auto world = sim::World::Build(scenario.terrain, scenario.seed);
  sim::Simulator simulator(world, scenario.ToSimConfig(), calibration, scenario.seed);

  nlohmann::json poses;
  poses["scenario"] = scenario.name;
  poses["seed"] = scenario.seed;
  poses["classes"] = nlohmann::json::object();
  for (int c = 0; c < core::kSurfaceClassCount; ++c)
    poses["classes"][std::to_string(c)] =
        std::string(core::SurfaceClassName(static_cast<core::SurfaceClass>(c)));
  poses["frames"] = nlohmann::json::array();

  core::Frame frame;
  cv::Mat rgb;
  for (std::int64_t i = 0; i < scenario.frames; ++i) {
    if (!simulator.Capture(frame)) break;
    const sim::GroundTruth& truth = simulator.truth();
    cv::cvtColor(frame.bgr, rgb, cv::COLOR_BGR2RGB);
    hw::WriteImage((out_dir / Numbered("frame", frame.index, "png")).string(), rgb);
    hw::WriteImage((out_dir / Numbered("depth", frame.index, "exr")).string(), truth.depth_m);
    hw::WriteImage((out_dir / Numbered("labels", frame.index, "png")).string(), truth.labels);
    // Stripe truth per row, one file per frame.
    {
      std::ofstream csv(out_dir / Numbered("stripe", frame.index, "csv"));
      csv << "stripe,row,col_px,lateral_m,height_m,lit,visible\n";
      for (std::size_t s = 0; s < truth.stripes.size(); ++s) {
        const sim::StripeTruth& st = truth.stripes[s];
        for (std::size_t v = 0; v < st.col_px.size(); ++v) {
          const auto num = [](double x) {
            return std::isfinite(x) ? std::to_string(x) : std::string();
          };
          csv << s << ',' << v << ',' << num(st.col_px[v]) << ',' << num(st.lateral_m[v]) << ','
              << num(st.height_m[v]) << ',' << int(st.lit[v]) << ',' << int(st.visible[v]) << '\n';
        }
      }
      if (!csv)
        throw std::runtime_error((out_dir / Numbered("stripe", frame.index, "csv")).string() +
                                 ": write failed");
    }
    nlohmann::json f;
    f["index"] = frame.index;
    f["time_s"] = frame.time_s;
    f["pose"] = {
        {"x_m", truth.pose.x_m}, {"y_m", truth.pose.y_m}, {"heading_rad", truth.pose.heading_rad}};
    f["world_from_robot"] = Matrix(truth.world_from_robot);
    f["world_from_camera"] = Matrix(truth.world_from_camera);
    f["exposure_s"] = frame.exposure_s;
    f["gain"] = frame.gain;
    f["laser_on"] = frame.laser_on;
    f["distance_m"] = truth.distance_m;
    f["true_shift_px"] = Finite(truth.true_shift_px);
    f["class_under_stripe"] = std::string(core::SurfaceClassName(truth.class_under_stripe));
    poses["frames"].push_back(f);
  }
  // poses.json atomically: temporary file, then rename.
  const std::filesystem::path poses_path = out_dir / "poses.json";
  const std::filesystem::path tmp = out_dir / "poses.json.tmp";
  {
    std::ofstream out(tmp);
    out << poses.dump(2) << '\n';
    if (!out) throw std::runtime_error(tmp.string() + ": write failed");
  }
  std::filesystem::rename(tmp, poses_path);
  std::printf("rendered %zu frames of '%s' into %s\n", poses["frames"].size(),
              scenario.name.c_str(), out_dir.string().c_str());
  return 0;
}

}  // namespace

void AddRenderVerb(CLI::App& root, VerbAction& action) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* render = root.add_subcommand(
      "render", "Render a scenario's frames with ground truth (images, depth, labels, poses)");
  render->add_option("scenario", args->scenario, "scenario file (YAML)")->required();
  render->add_option("--out", args->out, "output folder")->required();
  render->add_option("--frames", args->frames, "frames to render (overrides `frames`)");
  render->add_option("--seed", args->seed, "seed of every random stream (overrides `seed`)");
  render->add_option("--set", args->sets, "KEY=VALUE: set a scenario key by its dotted path")
      ->expected(1)
      ->take_all();
  render->callback([args, &action] { action = [args] { return RunRender(*args); }; });
}

}  // namespace roughscan::app
