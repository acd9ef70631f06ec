// One run of a scenario end to end (docs/design.md §3): backend -> core::FrameLoop (capture
// -> core::RoughnessPipeline -> observers: eval::TruthScorer, the experiment recorder,
// progress) -> report.json, series.csv and figures in the output folder. `roughscan run` is a thin
// shell around RunScenario.
#pragma once

#include <cstdio>
#include <filesystem>

#include "app/report.hpp"
#include "app/run_checks.hpp"
#include "app/run_health.hpp"
#include "app/scenario.hpp"
#include "eval/scoring.hpp"

namespace roughscan::app {

struct RunOptions {
  std::filesystem::path out_dir;        // where report.json, series.csv, figures/ go
  bool figures = true;                  // run scripts/figures.py when matplotlib is available
  std::filesystem::path terrain_cache;  // built terrains shared by runs (MakeBackend), or none
  bool progress = true;                 // progress display on stderr
  std::FILE* summary = stdout;          // short summary (null: none)
  std::FILE* warnings = stderr;         // the run's warnings, one line each (null: none)
};

struct RunOutcome {
  Json report;
  eval::RunScores scores;
  std::filesystem::path report_path;
  std::string figures_note;  // what happened to the figures ("written to ...", "skipped: ...")
  RunHealth health;          // the run's warnings (app/run_health.hpp)
  std::vector<CheckResult> checks;  // the scenario's checks, evaluated (app/run_checks.hpp)
};

// Where the simulated robot stopped at the terrain's edge (stopped = false otherwise).
EdgeStop EdgeStopOf(const sim::Simulator* simulator);

// The end of every run kind: adds `warnings` (outcome.health) to the report, evaluates the
// scenario's checks against it and adds `checks`.
void FinishReport(const Scenario& scenario, RunOutcome& outcome);

// The lines every run kind prints after its summary: warnings (to options.warnings), then
// the checks' PASS/FAIL lines (to options.summary).
void PrintVerdicts(const RunOptions& options, const RunOutcome& outcome);

// Runs `scenario`; throws InputError for bad input, std::runtime_error on failure.
RunOutcome RunScenario(const Scenario& scenario, const RunOptions& options);

// The figure script: next to an installed binary (share/roughscan/scripts/figures.py) or
// in the source tree; empty when neither exists.
std::filesystem::path FigureScript();

// Makes OUT/figures/*.png with /usr/bin/python3 + matplotlib; returns a one-line note.
std::string MakeFigures(const std::filesystem::path& out_dir);

// The figure script started before the run's frames, so that the interpreter's start and
// matplotlib's import (about 0.4 s of CPU, the larger part of a short run's figures)
// overlap the frames: the script imports, then waits on its standard input (a socket) for
// the word to draw. Draw() gives it and returns MakeFigures' note; a process never told to
// draw (the run failed or ended early) is told to stop on destruction and draws nothing.
class FigureProcess {
 public:
  // Starts the script for `out_dir` (nothing when `requested` is false; Draw() then says
  // "not requested"). With `early` false it is started by Draw() instead: a run on the
  // robot's camera keeps the CPU for its frames.
  FigureProcess(const std::filesystem::path& out_dir, bool requested, bool early = true);
  ~FigureProcess();
  FigureProcess(const FigureProcess&) = delete;
  FigureProcess& operator=(const FigureProcess&) = delete;

  // After report.json and series.csv are written: tells the started script to draw and
  // returns at once (nothing when it was not started early), so other output can be
  // written meanwhile.
  void Tell();
  // Draws (Tell() if not yet told) and waits; the one-line note.
  std::string Draw();

 private:
  void Stop();

  bool told_ = false;

  bool requested_ = false;
  std::string skipped_;  // why it did not start (a note), else ""
  int socket_ = -1;      // our end of the script's standard input
  int pid_ = -1;
  std::filesystem::path out_dir_;
};

}  // namespace roughscan::app
