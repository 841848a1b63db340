// rowtrace: a ray tracer that renders one image across the ranks of an MPI job.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include "accel/accel.h"
#include "accel/isa.h"
#include "cli/compare_command.h"
#include "cli/info.h"
#include "cli/render_command.h"
#include "cli/simulate_command.h"
#include "cli/tachyon_options.h"
#include "cluster/launch.h"
#include "core/error.h"
#include "core/interrupt_cleanup.h"
#include "core/text.h"
#include "scene/builtin_scenes.h"
#include "scene/load_scene.h"

int main(int argc, char** argv) {
  using namespace rowtrace;
  InstallInterruptCleanup();
  CLI::App app{
      "rowtrace: renders one image across the ranks of an MPI job, tracing fewer pixels than it "
      "has"};
  app.require_subcommand(1);
  // A repeated option takes its last value, as in most Unix tools and POV-Ray, so that a
  // job script's defaults can be overridden by the arguments that follow them.
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.footer("A repeated option takes its last value.");
  app.set_version_flag("--version", std::string("rowtrace ") + ROWTRACE_VERSION);

  RenderOptions render;
  CLI::App* render_cmd = app.add_subcommand("render", "Render a scene to an image");
  AddRenderOptions(*render_cmd, render);
  CLI::App* scenes_cmd =
      app.add_subcommand("scenes", "List the built-in scenes and the shipped scene files");
  CLI::App* info_cmd =
      app.add_subcommand("info", "Print library versions, the CPU ISA and thread count");
  CompareOptions compare;
  CLI::App* compare_cmd =
      app.add_subcommand("compare", "Compare image B against reference A: PSNR, SSIM, differences");
  AddCompareOptions(*compare_cmd, compare);
  SimulateOptions simulate;
  CLI::App* simulate_cmd = app.add_subcommand(
      "simulate",
      "Predict render time and speedup on many ranks from a --profile of a real render");
  AddSimulateOptions(*simulate_cmd, simulate);

  try {
    // CLI11 takes a misspelt subcommand for a stray argument and says only that one is
    // required: name it, and the nearest.
    if (argc > 1 && argv[1][0] != '-') {
      std::vector<std::string> names;
      for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
      if (std::find(names.begin(), names.end(), argv[1]) == names.end()) {
        if (LaunchRank() == 0)
          std::fprintf(stderr, "error: unknown subcommand %s%s (known: %s)\n",
                       Quoted(argv[1]).c_str(), Suggest(argv[1], names).c_str(),
                       Join(names).c_str());
        return 2;
      }
    }
    // Tachyon's habits (-res W H, -aasamples N, ...) become rowtrace's options.
    std::vector<std::string> args(argv + 1, argv + argc);
    try {
      if (!args.empty() && args[0] == "render") args = TranslateTachyonOptions(args);
    } catch (const UsageError& e) {
      if (LaunchRank() == 0)
        std::fprintf(stderr, "error: %s (see rowtrace render --help)\n", e.what());
      return 2;
    }
    std::reverse(args.begin(), args.end());  // CLI11 takes a vector back to front
    app.name(argv[0]);
    try {
      app.parse(args);
    } catch (const CLI::CallForHelp& e) {
      return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
      return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
      return app.exit(e);
    } catch (const CLI::ParseError& e) {
      // Every rank parses the same command line: one of them says what is wrong.
      if (LaunchRank() == 0) std::fprintf(stderr, "error: %s (see rowtrace --help)\n", e.what());
      return 2;
    }
    // The ISA is chosen (or ROWTRACE_ISA refused) before anything runs a kernel.
    ActiveIsa();
    if (render_cmd->parsed()) return RunRender(render);
    if (compare_cmd->parsed()) return RunCompare(compare);
    if (simulate_cmd->parsed()) return RunSimulate(simulate);
    if (scenes_cmd->parsed()) {
      for (const auto& s : BuiltinScenes())
        std::printf("%-12s %s\n", s.name.c_str(), s.summary.c_str());
      for (const auto& [name, path] : ListShippedScenes())
        if (!MakeBuiltinScene(name)) std::printf("%-12s %s\n", name.c_str(), path.c_str());
      return 0;
    }
    if (info_cmd->parsed()) {
      PrintInfo();
      return 0;
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return e.exit_code();
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
