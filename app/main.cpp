// splitsph: command line (docs/user-guide.md, "The command line").
//   splitsph run CASE.yaml [--out DIR] [--set key.path=value ...] [--threads N]
//   splitsph kernel-error [--h-over-dx X] [--step S] [--dimension 2|3] [--out DIR]
//   splitsph keys [--reference FILE] [--markdown FILE]
#include <CLI/CLI.hpp>
#include <cstdio>

#include "app/kernel_error_cmd.hpp"
#include "app/keys_cmd.hpp"
#include "app/runner.hpp"
#include "mpi/comm.hpp"
#include "src/version.hpp"

int main(int argc, char** argv) {
  sph::mpi::Environment env(argc, argv);
  int code = 0;
  {
    sph::mpi::Comm comm;
    CLI::App app{"splitsph: SPH for free-surface flow with dynamic particle refinement"};
    app.set_version_flag("--version", std::string(sph::version()));
    app.require_subcommand(1);

    sph::app::RunOptions run;
    auto* cmd_run = app.add_subcommand("run", "run a case");
    cmd_run->add_option("case", run.case_file, "case file (YAML)")->required();
    cmd_run->add_option("--out", run.out_dir, "output folder (default out/<case name>)");
    cmd_run->add_option("--set", run.overrides, "override a case key: key.path=value (repeatable)");
    cmd_run->add_option("--threads", run.threads, "OpenMP threads per rank")->check(CLI::PositiveNumber);
    cmd_run->add_flag("--quiet", run.quiet, "no progress output");
    cmd_run->add_option(
        "--restart", run.restart,
        "continue from a checkpoint file, or 'latest' (newest complete one in the output folder)");

    sph::KernelErrorOptions ke;
    auto* cmd_ke =
        app.add_subcommand("kernel-error", "kernel-gradient error map E(epsilon, alpha) (paper Fig. 1)");
    cmd_ke->add_option("--h-over-dx", ke.h_over_dx, "h0 / d_ref of the parent particle")
        ->capture_default_str();
    cmd_ke->add_option("--step", ke.step, "grid step in epsilon and alpha")->capture_default_str();
    cmd_ke->add_option("--dimension", ke.dimension, "2: square pattern (4 daughters); 3: cube pattern (8)")
        ->check(CLI::IsMember({2, 3}))
        ->capture_default_str();
    cmd_ke->add_option("--out", ke.out_dir, "output folder")->capture_default_str();
    bool no_png = false;
    cmd_ke->add_flag("--no-png", no_png, "write the CSV only");

    sph::KeysOptions keys;
    auto* cmd_keys = app.add_subcommand(
        "keys", "the case keys from the schema: a Markdown table on stdout, or the files below");
    cmd_keys->add_option("--reference", keys.reference, "write cases/reference.yaml here");
    cmd_keys->add_option("--markdown", keys.markdown, "write docs/case_keys.md here");

    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      code = comm.root() ? app.exit(e) : (e.get_exit_code() == 0 ? 0 : 2);
      if (code != 0) code = 2;
      return code;
    }
    if (*cmd_run) {
      code = sph::app::run_main(comm, run);
    } else if (*cmd_ke) {
      ke.png = !no_png;
      code = comm.root() ? sph::kernel_error_main(ke) : 0;
    } else if (*cmd_keys) {
      code = comm.root() ? sph::keys_main(keys) : 0;
    }
  }
  return code;
}
